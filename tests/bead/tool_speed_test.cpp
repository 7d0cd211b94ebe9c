// The carriage's speed along the bead: windows of arc length, the ends left out, the spread.
#include "autoseal/bead/tool_speed.h"

#include <gtest/gtest.h>

#include <cmath>

namespace autoseal::bead {
namespace {

// Along X from 0 to `length` mm, 1 ms samples, at `speed_at(x)` mm/s, laying throughout.
ToolSpeedProfile straight(double length, double (*speed_at)(double x)) {
  ToolSpeedProfile p;
  p.start(0, {0, 0});
  double x = 0, t = 0;
  while (x < length) {
    x = std::min(length, x + speed_at(x) / 1000.0);
    t += 0.001;
    p.sample(t, {x, 0}, true);
  }
  return p;
}

double even(double) { return 20.0; }
// Slower by a quarter over 20..30 mm: a corner slowed too much, say.
double dip(double x) { return x >= 20 && x < 30 ? 15.0 : 20.0; }
// Slow in the first and last 10 mm: the run-up and the stop, which the figure leaves out.
double slow_ends(double x) { return x < 9 || x > 91 ? 5.0 : 20.0; }

TEST(ToolSpeedProfile, AnEvenSpeedHasNoSpread) {
  const ToolSpeedFigures f = straight(100, &even).figures();
  // The bead starts at the first sample laying, 0.02 mm in: 79.98 mm in whole 2 mm windows.
  EXPECT_EQ(f.windows, 39u);
  EXPECT_NEAR(f.mean_mm_s, 20.0, 0.05);
  EXPECT_LT(f.cv, 0.002);
}

TEST(ToolSpeedProfile, TheEndsAreLeftOut) {
  const ToolSpeedFigures f = straight(100, &slow_ends).figures();
  EXPECT_NEAR(f.min_mm_s, 20.0, 0.1);
  EXPECT_LT(f.cv, 0.003);
}

TEST(ToolSpeedProfile, ASlowStretchShowsInTheSpread) {
  const ToolSpeedFigures f = straight(100, &dip).figures();
  EXPECT_NEAR(f.min_mm_s, 15.0, 0.1);
  EXPECT_NEAR(f.max_mm_s, 20.0, 0.1);
  // 5 of 40 windows at 15, 35 at 20.
  const double mean = (5 * 15.0 + 35 * 20.0) / 40;
  const double sd = std::sqrt((5 * (15 - mean) * (15 - mean) + 35 * (20 - mean) * (20 - mean)) / 40);
  EXPECT_NEAR(f.cv, sd / mean, 0.003);
}

TEST(ToolSpeedProfile, OnlyTheStretchWithTheValveOpenCounts) {
  ToolSpeedProfile p;
  p.start(0, {0, 0});
  double t = 0;
  // 50 mm at 40 mm/s with the valve closed (a travel, say), then 100 mm at 20 mm/s laying.
  for (double x = 0; x < 50;) {
    x += 0.04;
    t += 0.001;
    p.sample(t, {x, 0}, false);
  }
  for (double y = 0; y < 100;) {
    y += 0.02;
    t += 0.001;
    p.sample(t, {50, y}, true);
  }
  const ToolSpeedFigures f = p.figures();
  EXPECT_EQ(f.windows, 39u);
  EXPECT_NEAR(f.max_mm_s, 20.0, 0.1);
}

TEST(ToolSpeedProfile, ABeadTooShortToJudgeHasNoWindows) {
  EXPECT_EQ(straight(21, &even).figures().windows, 0u);
  ToolSpeedProfile never;
  never.start(0, {0, 0});
  never.sample(0.001, {1, 0}, false);
  EXPECT_EQ(never.figures().windows, 0u);
}

}  // namespace
}  // namespace autoseal::bead
