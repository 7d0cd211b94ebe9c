// The bead along a path: bins by the carriage's arc length, its figures against nominal, the
// closure of a closed path, the CSV and the plot.
#include "autoseal/bead/bead_profile.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <string>

#include <opencv2/imgcodecs.hpp>

#include "autoseal/bead/bead_plot.h"

namespace autoseal::bead {
namespace {

constexpr double kFlow = 20.0;   // mm^3/s
constexpr double kSpeed = 20.0;  // mm/s: 1 mm^3 per mm nominal
constexpr double kNominal = kFlow / kSpeed;

// A square of side `side` mm run at `speed_at(s)` mm/s with a constant flow, 1 ms steps, and
// what flows in `stop_ms` at rest at the end.
BeadProfile square(double side, double (*speed_at)(double s), int stop_ms = 0) {
  BeadProfile b;
  b.start({0, 0});
  double s = 0;
  const auto at = [&](double arc) {
    const double e = std::fmod(arc, 4 * side);
    if (e < side) return BeadPoint{e, 0};
    if (e < 2 * side) return BeadPoint{side, e - side};
    if (e < 3 * side) return BeadPoint{3 * side - e, side};
    return BeadPoint{0, 4 * side - e};
  };
  while (s < 4 * side) {
    const double step = speed_at(s) / 1000.0;
    const double next = std::min(4 * side, s + step);
    // The last step is cut at the end, and so is its share of the millisecond's flow.
    b.deposit(next >= 4 * side ? BeadPoint{0, 0} : at(next), kFlow / 1000.0 * (next - s) / step);
    s = next;
  }
  b.end_path();
  for (int i = 0; i < stop_ms; ++i) b.deposit({0, 0}, kFlow / 1000.0);
  return b;
}

double constant(double) { return kSpeed; }
// 30 % faster along the square's second side: a diagonal at per-axis speed, say.
double faster_on_side_two(double s) { return s >= 40 && s < 80 ? kSpeed * 1.3 : kSpeed; }

TEST(BeadProfile, AnEvenBeadAtConstantSpeedIsNominalEverywhere) {
  const BeadProfile b = square(40, &constant);
  const BeadFigures f = b.figures(kNominal, true);
  ASSERT_TRUE(f.any);
  EXPECT_NEAR(f.length_mm, 160, 1e-6);
  EXPECT_EQ(b.bins().size(), 320u) << "0.5 mm bins";
  EXPECT_LT(f.cv, 0.01);
  EXPECT_NEAR(f.min_ratio, 1.0, 0.01);
  EXPECT_NEAR(f.max_ratio, 1.0, 0.01);
  EXPECT_EQ(f.blobs, 0u);
  EXPECT_EQ(f.gaps, 0u);
  EXPECT_TRUE(f.closed);
  EXPECT_EQ(f.closure_gap_mm, 0);
  EXPECT_EQ(f.closure_excess_mm, 0);
}

TEST(BeadProfile, AFasterStretchGetsLessPerMmAndShowsInTheCv) {
  const BeadFigures f = square(40, &faster_on_side_two).figures(kNominal, true);
  EXPECT_NEAR(f.min_ratio, 1 / 1.3, 0.01);
  EXPECT_NEAR(f.max_ratio, 1.0, 0.01);
  // A quarter of the bins at 1/1.3: the CV of {1 x 3/4, 0.769 x 1/4}.
  const double mean = 0.75 + 0.25 / 1.3;
  const double sd = std::sqrt(0.75 * (1 - mean) * (1 - mean) + 0.25 * (1 / 1.3 - mean) * (1 / 1.3 - mean));
  EXPECT_NEAR(f.cv, sd / mean, 0.01);
  EXPECT_EQ(f.gaps, 0u);
}

TEST(BeadProfile, FlowAtRestAfterTheEndIsABlobAtTheClosure) {
  const BeadProfile b = square(40, &constant, 100);  // 100 ms of flow with the carriage stopped
  const BeadFigures f = b.figures(kNominal, true);
  EXPECT_NEAR(f.after_end_mm3, 2.0, 1e-9);
  EXPECT_EQ(f.blobs, 1u);
  EXPECT_GT(f.closure_excess_mm, 0);
  EXPECT_GT(f.closure_max_ratio, 1.5);
  EXPECT_GT(f.max_ratio, 1.5);
}

TEST(BeadProfile, AValveOpenLateLeavesAGapAtTheStart) {
  BeadProfile b;
  b.start({0, 0});
  for (int ms = 1; ms <= 4000; ++ms) {
    const double x = ms * kSpeed / 1000.0;
    b.deposit({x, 0}, ms > 100 ? kFlow / 1000.0 : 0.0);  // 2 mm without material
  }
  b.end_path();
  const BeadFigures f = b.figures(kNominal, false);
  EXPECT_EQ(f.gaps, 4u) << "the first 2 mm, four bins";
  EXPECT_FALSE(f.closed);
  EXPECT_EQ(f.closure_gap_mm, 0) << "no closure on an open path";
  const BeadFigures closed = b.figures(kNominal, true);
  EXPECT_NEAR(closed.closure_gap_mm, 2.0, 1e-9);
}

TEST(BeadProfile, TheCsvHasARowPerBinAndThePlotIsAPng) {
  const BeadProfile b = square(20, &faster_on_side_two, 50);
  const std::string csv = ::testing::TempDir() + "bead_profile_test.csv";
  b.write_csv(csv, kNominal);
  std::ifstream in(csv);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "s_mm,volume_mm3_per_mm,ratio,x_mm,y_mm");
  size_t rows = 0;
  while (std::getline(in, line)) ++rows;
  EXPECT_EQ(rows, b.bins().size());

  const std::string png = ::testing::TempDir() + "bead_profile_test.png";
  write_bead_plot(b, b.figures(kNominal, true), png);
  const cv::Mat img = cv::imread(png);
  ASSERT_FALSE(img.empty());
  EXPECT_EQ(img.cols, 1400);
  EXPECT_EQ(img.rows, 1000);
  EXPECT_THROW(write_bead_plot(b, b.figures(kNominal, true), "/nonexistent/dir/bead.png"), std::runtime_error);
  EXPECT_THROW(b.write_csv("/nonexistent/dir/bead.csv", kNominal), std::runtime_error);
}

}  // namespace
}  // namespace autoseal::bead
