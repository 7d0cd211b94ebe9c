// Synthetic photos with exactly known outlines: the codes, integrated from start_mm, must close and
// stay within the Hausdorff bars of the true outline (1.8 mm at 320x240, 1.15 mm at 1600x1200
// and above).
#include <gtest/gtest.h>

#include <cstdio>
#include <ostream>
#include <set>
#include <string>
#include <vector>

#include "autoseal/vision/lattice.h"
#include "autoseal/vision/photo.h"
#include "autoseal/vision/pipeline.h"
#include "scene/scene.h"

namespace autoseal::vision {
namespace {

using scene::PartKind;
using scene::SceneOptions;

struct Case {
  std::string name;
  SceneOptions scene;
  Method method = Method::kContour;
};

void PrintTo(const Case& c, std::ostream* os) { *os << c.name; }

double bar_for(cv::Size size) { return size.width >= 1600 ? 1.15 : 1.8; }

std::vector<cv::Point2d> integrated_path_mm(const SealpathResult& result) {
  const LatticePoint start(static_cast<int>(std::lround(result.start_mm.x / result.step_mm)),
                           static_cast<int>(std::lround(result.start_mm.y / result.step_mm)));
  const std::vector<LatticePoint> points = integrate_codes(start, result.codes);
  EXPECT_EQ(points.back(), points.front()) << "path does not close on its start";
  std::vector<cv::Point2d> path;
  for (size_t i = 0; i + 1 < points.size(); ++i) path.push_back(cv::Point2d(points[i]) * result.step_mm);
  return path;
}

void expect_good_path(const SealpathResult& result) {
  // No zero codes, and no segment travelled twice (in either direction).
  std::set<std::pair<std::pair<int, int>, std::pair<int, int>>> segments;
  const LatticePoint start(static_cast<int>(std::lround(result.start_mm.x / result.step_mm)),
                           static_cast<int>(std::lround(result.start_mm.y / result.step_mm)));
  const std::vector<LatticePoint> points = integrate_codes(start, result.codes);
  for (size_t i = 0; i < result.codes.size(); ++i) {
    ASSERT_NE(result.codes[i], DirectionCode::kStop) << "zero code at " << i;
    auto a = std::make_pair(points[i].x, points[i].y);
    auto b = std::make_pair(points[i + 1].x, points[i + 1].y);
    if (b < a) std::swap(a, b);
    EXPECT_TRUE(segments.insert({a, b}).second) << "segment retraced at code " << i;
  }
}

double run_case(const Case& c) {
  const scene::Scene scene = scene::render_scene(c.scene);
  SealpathOptions options;
  options.field = FieldSize{c.scene.field_width_mm, c.scene.field_width_mm * c.scene.size.height / c.scene.size.width};
  options.method = c.method;
  const SealpathResult result = run_sealpath(to_gray8(scene.image), options);
  expect_good_path(result);
  const std::vector<cv::Point2d> path = integrated_path_mm(result);
  const double hausdorff = scene::hausdorff_mm(path, scene.outline_mm);
  std::printf("[ %-34s ] %zu codes, Hausdorff %.3f mm (issue bar %.2f)\n", c.name.c_str(), result.codes.size(),
              hausdorff, bar_for(c.scene.size));
  // The start is the left-most path point and the path runs clockwise.
  for (const LatticePoint& p : result.lattice) EXPECT_GE(p.x, result.lattice.front().x);
  EXPECT_LT(signed_area2(result.lattice), 0.0);
  return hausdorff;
}

class SyntheticPhoto : public ::testing::TestWithParam<Case> {};

TEST_P(SyntheticPhoto, PathClosesAndFollowsTheTrueOutline) {
  const Case& c = GetParam();
  const double hausdorff = run_case(c);
  RecordProperty("hausdorff_mm", std::to_string(hausdorff));
  EXPECT_LE(hausdorff, bar_for(c.scene.size));
}

SceneOptions make(PartKind kind, cv::Size size) {
  SceneOptions o;
  o.part = kind;
  o.size = size;
  return o;
}

std::vector<Case> cases() {
  std::vector<Case> out;
  const cv::Size small(320, 240);
  const cv::Size large(1600, 1200);
  for (const PartKind kind : {PartKind::kRoundedRectangle, PartKind::kChamferedCover, PartKind::kLBracket,
                              PartKind::kPlateWithEars, PartKind::kEngineBlock, PartKind::kFilletedEars,
                              PartKind::kFilletedL}) {
    for (const cv::Size size : {small, large}) {
      out.push_back({std::string(scene::to_string(kind)) + "_" + std::to_string(size.width) + "_contour", make(kind, size), Method::kContour});
    }
  }
  // The paper's method on the shapes it can handle (every column crosses the outline once above and
  // once below the centre row).
  for (const PartKind kind : {PartKind::kRoundedRectangle, PartKind::kChamferedCover, PartKind::kPlateWithEars}) {
    for (const cv::Size size : {small, large}) {
      out.push_back({std::string(scene::to_string(kind)) + "_" + std::to_string(size.width) + "_paper", make(kind, size), Method::kPaper});
    }
  }
  // Harder conditions, contour method.
  auto with = [&](const std::string& name, PartKind kind, cv::Size size, auto&& tweak) {
    SceneOptions o = make(kind, size);
    tweak(o);
    out.push_back({name, o, Method::kContour});
  };
  with("washer_on_background_320", PartKind::kLBracket, small, [](SceneOptions& o) { o.stray_washer = true; });
  with("shadow_320", PartKind::kChamferedCover, small, [](SceneOptions& o) { o.shadow = true; });
  with("shadow_1600", PartKind::kEngineBlock, large, [](SceneOptions& o) { o.shadow = true; });
  with("glare_320", PartKind::kRoundedRectangle, small, [](SceneOptions& o) { o.glare = true; });
  with("dim_light_320", PartKind::kPlateWithEars, small, [](SceneOptions& o) { o.light = 0.25; o.noise_sigma = 1.5; });
  with("noisy_jpeg_320", PartKind::kEngineBlock, small, [](SceneOptions& o) { o.noise_sigma = 5.0; o.jpeg_quality = 70; });
  with("strong_gradient_1600", PartKind::kLBracket, large, [](SceneOptions& o) { o.gradient = 0.55; o.jpeg_quality = 85; });
  with("rotated_17deg_320", PartKind::kChamferedCover, small, [](SceneOptions& o) { o.rotation_deg = 17; });
  with("rotated_33deg_1600", PartKind::kLBracket, large, [](SceneOptions& o) { o.rotation_deg = -33; o.stray_washer = true; });
  with("everything_640", PartKind::kEngineBlock, cv::Size(640, 480), [](SceneOptions& o) {
    o.stray_washer = true; o.shadow = true; o.glare = true; o.noise_sigma = 3; o.jpeg_quality = 80; o.rotation_deg = 5;
  });
  // Small concave fillets (2 to 6 mm) and rounded corners, field mode's weakest case at 1.25 mm/px:
  // turned and shifted by fractions of a pixel so the fillets fall differently on the pixel grid.
  const struct {
    const char* name;
    PartKind kind;
    double rotation_deg;
    cv::Point2d centre_mm;
  } fillet_scenes[] = {
      {"filleted_ears_rot7_320", PartKind::kFilletedEars, 7.0, {200.4, -150.3}},
      {"filleted_ears_rotm24_320", PartKind::kFilletedEars, -24.0, {199.1, -149.6}},
      {"filleted_ears_rot45_320", PartKind::kFilletedEars, 45.0, {200.7, -150.9}},
      {"filleted_ears_rot90_320", PartKind::kFilletedEars, 90.0, {201.6, -149.2}},
      {"filleted_l_rot12_320", PartKind::kFilletedL, 12.0, {200.9, -150.5}},
      {"filleted_l_rotm31_320", PartKind::kFilletedL, -31.0, {199.4, -150.2}},
      {"filleted_l_rot180_320", PartKind::kFilletedL, 180.0, {200.3, -149.5}},
      {"filleted_l_shift_320", PartKind::kFilletedL, 0.0, {200.6, -150.6}},
  };
  for (const auto& f : fillet_scenes) {
    with(f.name, f.kind, small, [&](SceneOptions& o) { o.rotation_deg = f.rotation_deg; o.centre_mm = f.centre_mm; });
  }
  with("filleted_ears_jpeg_1600", PartKind::kFilletedEars, large, [](SceneOptions& o) { o.rotation_deg = 13; o.jpeg_quality = 85; });
  with("camera_4000", PartKind::kEngineBlock, cv::Size(4000, 3000), [](SceneOptions& o) { o.jpeg_quality = 90; o.noise_sigma = 3; });
  return out;
}

// The paper's quadrant scan takes, per column, one run from the top and one from the bottom of the
// projection box: the top edge of the L bracket's foot lies below the centre row and is never reached,
// so the path cuts across from the upright to the end of the foot. The failure is by construction
// (docs/vision.md, "Limits of the paper's method"); the contour method follows the foot.
TEST(PaperMethodLimits, LBracketFootIsCutAcross) {
  const scene::Scene scene = scene::render_scene(make(PartKind::kLBracket, {1600, 1200}));
  SealpathOptions options;
  options.field = FieldSize{400.0, 300.0};
  options.method = Method::kPaper;
  const SealpathResult paper = run_sealpath(to_gray8(scene.image), options);
  const double paper_error = scene::hausdorff_mm(integrated_path_mm(paper), scene.outline_mm);
  options.method = Method::kContour;
  const SealpathResult contour = run_sealpath(to_gray8(scene.image), options);
  const double contour_error = scene::hausdorff_mm(integrated_path_mm(contour), scene.outline_mm);
  std::printf("L bracket 1600: paper %.2f mm, contour %.2f mm\n", paper_error, contour_error);
  EXPECT_GT(paper_error, 20.0);  // the foot's top edge (70 mm high, 160 mm long) is skipped
  EXPECT_LE(contour_error, 1.15);
}

std::string case_name(const ::testing::TestParamInfo<Case>& param_info) { return param_info.param.name; }

INSTANTIATE_TEST_SUITE_P(Scenes, SyntheticPhoto, ::testing::ValuesIn(cases()), case_name);

}  // namespace
}  // namespace autoseal::vision
