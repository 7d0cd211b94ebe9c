#include "autoseal/sender/rtt_estimator.h"

#include <gtest/gtest.h>

namespace autoseal::sender {
namespace {

using std::chrono::milliseconds;

RttEstimator make() { return RttEstimator(milliseconds(250), milliseconds(50), milliseconds(1000)); }

TEST(RttEstimator, StartsAtTheInitialTimeout) {
  const RttEstimator r = make();
  EXPECT_FALSE(r.has_samples());
  EXPECT_EQ(r.rto(), milliseconds(250));
}

TEST(RttEstimator, FollowsRfc6298) {
  RttEstimator r = make();
  r.add_sample(milliseconds(40));  // srtt 40, rttvar 20 -> 120
  EXPECT_EQ(r.srtt(), milliseconds(40));
  EXPECT_EQ(r.rttvar(), milliseconds(20));
  EXPECT_EQ(r.rto(), milliseconds(120));
  r.add_sample(milliseconds(80));  // rttvar 3/4*20 + 1/4*40 = 25; srtt 7/8*40 + 1/8*80 = 45
  EXPECT_EQ(r.rttvar(), milliseconds(25));
  EXPECT_EQ(r.srtt(), milliseconds(45));
  EXPECT_EQ(r.rto(), milliseconds(145));
  EXPECT_EQ(r.min_sample(), milliseconds(40));
  EXPECT_EQ(r.max_sample(), milliseconds(80));
  EXPECT_EQ(r.mean_sample(), milliseconds(60));
}

TEST(RttEstimator, ClampsToTheProtocolsBounds) {
  RttEstimator fast = make();
  fast.add_sample(milliseconds(2));
  EXPECT_EQ(fast.rto(), milliseconds(50));
  RttEstimator slow = make();
  slow.add_sample(milliseconds(900));
  EXPECT_EQ(slow.rto(), milliseconds(1000));
}

TEST(RttEstimator, DoublesOnEachExpiryUntilTheCeilingAndResets) {
  RttEstimator r = make();
  r.add_sample(milliseconds(20));  // 20 + 4*10 = 60
  EXPECT_EQ(r.rto(), milliseconds(60));
  r.back_off();
  EXPECT_EQ(r.rto(), milliseconds(120));
  r.back_off();
  EXPECT_EQ(r.rto(), milliseconds(240));
  for (int i = 0; i < 10; ++i) r.back_off();
  EXPECT_EQ(r.rto(), milliseconds(1000));
  r.clear_back_off();
  EXPECT_EQ(r.rto(), milliseconds(60));
}

}  // namespace
}  // namespace autoseal::sender
