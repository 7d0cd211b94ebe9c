// The path reference's speed along the path: a diagonal code moves its axes at 1/sqrt(2) of the
// path speed, so the tool keeps its speed across straight and diagonal codes, and a turn slows
// the tool only as far as junction_dv asks of the axis whose velocity changes most.
#include "autoseal/core/motion.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "autoseal/core/code_queue.h"

namespace autoseal::core {
namespace {

using D = DirectionCode;

// Runs the reference over `codes`, all available, and returns the tool's speed (counts per tick,
// the hypotenuse of the axes' velocities) at every tick, with the code it was in.
struct Tick {
  double speed;
  uint32_t index;
};
std::vector<Tick> run(const std::vector<D>& codes, const ControllerConfig& config) {
  CodeQueueStorage storage{};
  CodeQueue queue(storage);
  queue.reset(0);
  for (D c : codes) EXPECT_TRUE(queue.push(c));
  PathReference reference;
  reference.reset(0, config.counts_per_step());
  std::vector<Tick> ticks;
  const uint32_t end = static_cast<uint32_t>(codes.size());
  for (int i = 0; i < 100000 && (reference.index() < end); ++i) {
    reference.tick(queue, end, false, config);
    ticks.push_back({std::hypot(reference.velocity_x_q8(), reference.velocity_y_q8()) / 256.0,
                     reference.index()});
  }
  EXPECT_EQ(reference.index(), end);
  return ticks;
}

TEST(PathReference, TheToolKeepsTheCruiseSpeedOnStraightAndDiagonalCodes) {
  const ControllerConfig config;
  std::vector<D> codes(20, D::kEast);
  codes.insert(codes.end(), 20, D::kNorthEast);
  const auto ticks = run(codes, config);
  const double cruise = config.cruise_speed_q8 / 256.0;
  size_t straight = 0, diagonal = 0;
  for (const Tick& t : ticks) {
    // Away from the start and the stop, and from the 45-degree turn between them.
    if (t.index >= 5 && t.index < 18) {
      EXPECT_NEAR(t.speed, cruise, 0.01 * cruise) << "straight code " << t.index;
      ++straight;
    }
    if (t.index >= 22 && t.index < 35) {
      EXPECT_NEAR(t.speed, cruise, 0.01 * cruise) << "diagonal code " << t.index;
      ++diagonal;
    }
  }
  EXPECT_GT(straight, 100u);
  EXPECT_GT(diagonal, 100u);
}

TEST(PathReference, AStaircaseOf45DegreeTurnsRunsAtTheCruiseSpeed) {
  // A lattice line at slope 1/3: E, E, NE repeated. The default junction_dv lets every turn
  // through at cruise: each changes an axis's velocity by 1/sqrt(2) of the path speed.
  const ControllerConfig config;
  ASSERT_GE(config.junction_dv_q8, config.cruise_speed_q8 * kInverseSqrt2Q8 / 256);
  std::vector<D> codes;
  for (int i = 0; i < 20; ++i) codes.insert(codes.end(), {D::kEast, D::kEast, D::kNorthEast});
  const auto ticks = run(codes, config);
  double lowest = 1e9;
  for (const Tick& t : ticks) {
    if (t.index >= 6 && t.index < 54) lowest = std::min(lowest, t.speed);
  }
  EXPECT_NEAR(lowest, config.cruise_speed_q8 / 256.0, 0.01 * config.cruise_speed_q8 / 256.0);
}

TEST(PathReference, ADiagonalCodeOfTheLargestStepKeepsItsLengthInTheLookahead) {
  // 65535 counts per step (HELLO's field at its top): a diagonal code's path length in Q8 is
  // 181/128 of 2^24 counts, whose product with 181 needs every bit of 32.
  CodeQueueStorage storage{};
  CodeQueue queue(storage);
  queue.reset(0);
  for (int i = 0; i < 3; ++i) ASSERT_TRUE(queue.push(D::kNorthEast));
  const ControllerConfig config;
  PathReference reference;
  reference.reset(0, 65535);
  int32_t top = 0;
  bool slowed_before_the_end = false;
  for (int i = 0; i < 2'000'000 && reference.index() < 3; ++i) {
    reference.tick(queue, 3, false, config);
    top = std::max(top, reference.speed_q8());
    // Braking from cruise takes under 300 counts of each axis: no slower than cruise until
    // the last thousand counts before the end.
    const int32_t to_end = 3 * 65535 - reference.position_x_counts();
    if (top == config.cruise_speed_q8 && to_end > 1000 && reference.speed_q8() < top) {
      slowed_before_the_end = true;
    }
  }
  EXPECT_EQ(reference.index(), 3u);
  EXPECT_EQ(top, config.cruise_speed_q8);
  EXPECT_FALSE(slowed_before_the_end);
}

TEST(PathReference, EachTurnIsLimitedByTheAxisWhoseVelocityChangesMost) {
  ControllerConfig config;
  config.cruise_speed_q8 = 16384;  // so that no limit is cut at the cruise speed
  config.junction_dv_q8 = 2560;
  const double dv = config.junction_dv_q8;
  // from, to, the largest change of an axis's velocity per unit of path speed.
  struct Turn {
    D from, to;
    double factor;
  };
  const double r = 1 / std::sqrt(2.0);
  const Turn turns[] = {
      {D::kEast, D::kEast, 0},           {D::kEast, D::kNorthEast, r},
      {D::kNorthEast, D::kEast, r},      {D::kEast, D::kNorth, 1},
      {D::kNorthEast, D::kSouthEast, 2 * r}, {D::kEast, D::kNorthWest, 1 + r},
      {D::kNorthEast, D::kWest, 1 + r},  {D::kEast, D::kWest, 2},
      {D::kNorthEast, D::kSouthWest, 2 * r}, {D::kWest, D::kSouthWest, r},
      {D::kSouth, D::kEast, 1},          {D::kNorthWest, D::kNorthEast, 2 * r},
  };
  for (const Turn& t : turns) {
    const int32_t limit = junction_speed_limit(t.from, t.to, config);
    if (t.factor == 0) {
      EXPECT_EQ(limit, config.cruise_speed_q8);
      continue;
    }
    // The inverses are a byte each in Q7: within 0.6 % (1/sqrt(2) is 91/128).
    EXPECT_NEAR(limit, dv / t.factor, dv / t.factor * 0.006 + 1)
        << to_value(t.from) << " -> " << to_value(t.to);
  }
  EXPECT_EQ(junction_speed_limit(D::kEast, D::kStop, config), 0);
  config.blend = false;
  EXPECT_EQ(junction_speed_limit(D::kEast, D::kEast, config), 0) << "stop-and-go";
}

}  // namespace
}  // namespace autoseal::core
