// The dispenser's flow against its closed forms: dead times, the first-order lag, and short pulses.
#include "autoseal/bead/dispenser.h"

#include <gtest/gtest.h>

#include <cmath>

namespace autoseal::bead {
namespace {

// Runs the valve `open` for `ms` in 1 ms steps; the volume that left the nozzle.
double run(Dispenser& d, bool open, int ms) {
  double v = 0;
  for (int i = 0; i < ms; ++i) v += d.step(open, 1.0);
  return v;
}

TEST(Dispenser, WithoutDeadTimeOrLagItFlowsExactlyWhileOpen) {
  Dispenser d(DispenserParams{10.0, 0, 0, 0});
  EXPECT_NEAR(run(d, true, 1000), 10.0, 1e-9);
  EXPECT_DOUBLE_EQ(run(d, false, 500), 0.0);
  EXPECT_FALSE(d.active());
}

TEST(Dispenser, TheOpenDeadTimeDelaysTheStartAndTheLagRampsIt) {
  const DispenserParams p{20.0, 30, 20, 15};
  Dispenser d(p);
  EXPECT_DOUBLE_EQ(run(d, true, 30), 0.0) << "nothing during the open dead time";
  // Then q(t) = Q (1 - e^{-t/tau}): over the next 100 ms, Q (t - tau (1 - e^{-t/tau})).
  const double t = 100, tau = 15;
  EXPECT_NEAR(run(d, true, 100), p.flow_mm3_s * (t - tau * (1 - std::exp(-t / tau))) / 1000, 1e-9);
  EXPECT_NEAR(d.flow_mm3_s(), p.flow_mm3_s * (1 - std::exp(-t / tau)), 1e-9);
}

TEST(Dispenser, ItKeepsFlowingForTheCloseDeadTimeThenDecays) {
  const DispenserParams p{20.0, 0, 20, 15};
  Dispenser d(p);
  run(d, true, 1000);  // settled at Q
  ASSERT_NEAR(d.flow_mm3_s(), 20.0, 1e-6);
  // Closed: Q for 20 ms more, then Q tau (1 - e^{-t/tau}) over t.
  EXPECT_NEAR(run(d, false, 20), 20.0 * 20 / 1000, 1e-6);
  EXPECT_TRUE(d.active());
  const double tail = run(d, false, 1000);
  EXPECT_NEAR(tail, 20.0 * 15 * (1 - std::exp(-1000.0 / 15)) / 1000, 1e-6);
  EXPECT_FALSE(d.active());
}

TEST(Dispenser, APulseShorterThanTheDifferenceOfTheDeadTimesLetsNothingOut) {
  // Open at 0 would reach the material at 30 ms, the close at 5 ms at 25 ms: changes keep the
  // order they were commanded in, so the close takes effect with the open, and nothing flows.
  Dispenser d(DispenserParams{20.0, 30, 20, 0});
  double v = run(d, true, 5);
  v += run(d, false, 200);
  EXPECT_DOUBLE_EQ(v, 0.0);
  EXPECT_FALSE(d.active());
}

TEST(Dispenser, StepsOfAnyLengthGiveTheSameVolume) {
  const DispenserParams p{20.0, 30, 20, 15};
  Dispenser fine(p), coarse(p);
  double a = run(fine, true, 300) + run(fine, false, 300);
  double b = coarse.step(true, 137.0) + coarse.step(true, 163.0) + coarse.step(false, 300.0);
  EXPECT_NEAR(a, b, 1e-9);
}

}  // namespace
}  // namespace autoseal::bead
