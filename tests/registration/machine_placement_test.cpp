// The fit of the mat's place on the machine from taught marker centres, and machine.yml.
#include "autoseal/registration/machine_placement.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <random>

#include "autoseal/registration/field_mat.h"

namespace autoseal::registration {
namespace {

namespace fs = std::filesystem;

// The mat's marker centres as the nozzle finds them on a mat turned by `deg` and shifted by
// `shift`, each off by up to `jitter_mm`.
std::vector<TaughtPoint> taught(double deg, cv::Point2d shift, double jitter_mm, std::vector<int> ids, unsigned seed = 1,
                                double scale = 1.0) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> jitter(-jitter_mm, jitter_mm);
  const double a = deg * CV_PI / 180;
  std::vector<TaughtPoint> points;
  for (const int id : ids) {
    const cv::Point2d f(FieldMat::kMarkerCentre[static_cast<size_t>(id)][0], FieldMat::kMarkerCentre[static_cast<size_t>(id)][1]);
    const cv::Point2d m(scale * (std::cos(a) * f.x - std::sin(a) * f.y) + shift.x + jitter(rng),
                        scale * (std::sin(a) * f.x + std::cos(a) * f.y) + shift.y + jitter(rng));
    points.push_back({id, f, m});
  }
  return points;
}

struct TempFile {
  fs::path path = fs::temp_directory_path() / ("machine_" + std::to_string(::getpid()) + "_" +
                                               ::testing::UnitTest::GetInstance()->current_test_info()->name() + ".yml");
  ~TempFile() { fs::remove(path); }
};

TEST(FieldToMachine, RecoversARotatedMatsAngleAndPlaceFromFourCentres) {
  const auto points = taught(1.7, {40, 360}, 0.05, {0, 1, 2, 3});
  const MachinePlacement p = fit_field_to_machine(points);
  EXPECT_NEAR(p.rotation_deg, 1.7, 0.02);
  const cv::Point2d origin = p.to_machine({0, 0});
  EXPECT_NEAR(origin.x, 40, 0.1);
  EXPECT_NEAR(origin.y, 360, 0.1);
  EXPECT_LT(p.max_residual_mm, 0.1);
  EXPECT_NEAR(p.scale, 1.0, 0.001);
  ASSERT_EQ(p.residuals_mm.size(), 4u);
}

TEST(FieldToMachine, TwoCentresAreEnoughOneIsNot) {
  const MachinePlacement p = fit_field_to_machine(taught(-3.0, {60, 380}, 0.0, {0, 2}));
  EXPECT_NEAR(p.rotation_deg, -3.0, 1e-9);
  EXPECT_THROW(fit_field_to_machine(taught(0, {0, 0}, 0, {1})), PlacementError);
}

TEST(FieldToMachine, RefusesAWrongScaleAndAMarkerTaughtOffItsCentre) {
  try {
    fit_field_to_machine(taught(0, {50, 350}, 0.0, {0, 1, 2, 3}, 1, 0.98));
    FAIL() << "a mat printed at 98 % accepted";
  } catch (const PlacementError& e) {
    EXPECT_NE(std::string(e.what()).find("wrong scale"), std::string::npos) << e.what();
  }
  auto points = taught(0.5, {50, 350}, 0.0, {0, 1, 2, 3});
  points[2].machine_mm.x += 1.5;
  try {
    fit_field_to_machine(points);
    FAIL() << "a marker 1.5 mm off accepted";
  } catch (const PlacementError& e) {
    EXPECT_NE(std::string(e.what()).find("marker 2"), std::string::npos) << e.what();
  }
}

TEST(MachineFile, WritesAndReadsBackTheTransform) {
  TempFile file;
  const MachinePlacement p = fit_field_to_machine(taught(2.5, {45.5, 352.25}, 0.03, {0, 1, 3}));
  write_machine_file(file.path, p);
  const MachinePlacement back = read_machine_file(file.path);
  for (int r = 0; r < 2; ++r) {
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(back.field_to_machine(r, c), p.field_to_machine(r, c), 1e-12);
  }
  EXPECT_NEAR(back.rotation_deg, 2.5, 0.05);
  EXPECT_NEAR(back.max_residual_mm, p.max_residual_mm, 1e-12);
}

TEST(MachineFile, ACorruptFileIsRefusedNamingTheKey) {
  TempFile file;
  const auto refused = [&](const std::string& text, const std::string& expected) {
    std::ofstream(file.path) << text;
    try {
      read_machine_file(file.path);
      ADD_FAILURE() << "accepted:\n" << text;
    } catch (const PlacementError& e) {
      EXPECT_NE(std::string(e.what()).find(expected), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(file.path.string()), std::string::npos) << e.what();
    }
  };
  refused("%YAML:1.0\n---\nscale: 1.0\n", "'field_to_machine': missing");
  refused("%YAML:1.0\n---\nfield_to_machine: !!opencv-matrix\n   rows: 3\n   cols: 2\n   dt: d\n   data: [1, 0, 0, 1, 0, 0]\n",
          "2 x 3");
  refused("%YAML:1.0\n---\nfield_to_machine: !!opencv-matrix\n   rows: 2\n   cols: 3\n   dt: d\n   data: [2, 0, 0, 0, 2, 0]\n",
          "rotation");
  refused("%YAML:1.0\n---\nfield_to_machine: !!opencv-matrix\n   rows: 2\n   cols: 3\n   dt: d\n   data: [1, 0, 0, 0, -1, 0]\n",
          "no mirror");
  refused("this is not yaml: [", "FileStorage");
  fs::remove(file.path);
  refused("", "FileStorage");
}

TEST(MachineFile, AMissingFileSaysHowToMakeIt) {
  try {
    read_machine_file("/nonexistent/machine.yml");
    FAIL();
  } catch (const PlacementError& e) {
    EXPECT_NE(std::string(e.what()).find("sealcal teach"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace autoseal::registration
