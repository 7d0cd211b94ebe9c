// The camera-scene renderer against its own truth: the mat's markers are found where the known camera
// projects them, the part's top outline projects onto the image's edge, the side walls show where a
// real camera sees them, and chessboard views calibrate back to the camera they were rendered with.
// AUTOSEAL_SAVE_RENDERS=DIR saves the renders for a look.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <numbers>
#include <ostream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <opencv2/aruco.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "autoseal/registration/field_mat.h"
#include "scene/camera_scene.h"
#include "scene/scene.h"

namespace autoseal::scene {
namespace {

using registration::FieldMat;

void save(const std::string& name, const cv::Mat& image) {
  const char* dir = std::getenv("AUTOSEAL_SAVE_RENDERS");
  if (dir != nullptr && *dir != '\0') cv::imwrite(std::string(dir) + "/" + name + ".png", image);
}

const MatTexture& shared_mat() {
  static const MatTexture mat = field_mat_texture(10.0);
  return mat;
}

PrismPart prism(std::vector<cv::Point2d> outline, double height) {
  PrismPart part;
  part.outline_mm = std::move(outline);
  part.height_mm = height;
  return part;
}

cv::Mat grey_of(const cv::Mat& image) {
  cv::Mat grey;
  cv::cvtColor(image, grey, cv::COLOR_BGR2GRAY);
  return grey;
}

struct View {
  std::string name;
  CameraModel camera;
  TablePose table_to_camera;
  MatPlacement mat;
};

void PrintTo(const View& v, std::ostream* os) { *os << v.name; }

std::vector<View> views() {
  return {
      {"webcam_700_above_centre_tilt5", webcam_1280x960(), pose_looking_down({200, -150, 700}, 5.0, 0.0, 0.0), {}},
      {"webcam_off_centre", webcam_1280x960(), pose_looking_at({330, -60, 650}, {200, -150, 0}, 3.0), {}},
      {"webcam_mat_rotated", webcam_1280x960(), pose_looking_down({210, -140, 720}, -3.0, 4.0, 0.0), {{12.0, -8.0}, 6.0}},
      {"12mp_tilted", camera_12mp(), pose_looking_down({200, -150, 760}, 4.0, -6.0, 2.0), {}},
      {"12mp_off_centre_mat_rotated", camera_12mp(), pose_looking_at({80, -250, 780}, {205, -145, 0}, -4.0), {{-10.0, 15.0}, -8.0}},
  };
}

class MarkerViews : public ::testing::TestWithParam<View> {};

TEST_P(MarkerViews, MarkerCornersAreFoundAtTheirProjections) {
  const View& view = GetParam();
  CameraSceneOptions options;
  options.camera = view.camera;
  options.table_to_camera = view.table_to_camera;
  options.mat = shared_mat();
  options.mat_placement = view.mat;
  options.part = prism(part_outline_mm(PartKind::kEngineBlock, {200, -150}, 3.0), 120.0);
  const CameraScene scene = render_camera_scene(options);
  save("markers_" + view.name, scene.image);

  const cv::Ptr<cv::aruco::Dictionary> dictionary = cv::aruco::getPredefinedDictionary(FieldMat::kDictionary);
  cv::Ptr<cv::aruco::DetectorParameters> parameters = cv::aruco::DetectorParameters::create();
  parameters->cornerRefinementMethod = cv::aruco::CORNER_REFINE_SUBPIX;
  // The webcam sees the white margin only a few pixels wide: a small window keeps the refinement on it.
  parameters->cornerRefinementWinSize = view.camera.image_size.width > 2000 ? 5 : 2;
  std::vector<std::vector<cv::Point2f>> corners;
  std::vector<int> ids;
  cv::aruco::detectMarkers(grey_of(scene.image), dictionary, corners, ids, parameters);
  ASSERT_EQ(ids.size(), 4u) << "markers found: " << ids.size();
  double worst = 0.0;
  for (size_t k = 0; k < ids.size(); ++k) {
    ASSERT_GE(ids[k], 0);
    ASSERT_LT(ids[k], 4);
    const auto truth3 = registration::marker_corners(ids[k]);
    const std::vector<cv::Point2d> truth =
        project_points(scene.camera, scene.field_to_camera, std::vector<cv::Point3d>(truth3.begin(), truth3.end()));
    for (size_t c = 0; c < 4; ++c) {
      const double e = std::hypot(static_cast<double>(corners[k][c].x) - truth[c].x, static_cast<double>(corners[k][c].y) - truth[c].y);
      worst = std::max(worst, e);
      EXPECT_LT(e, 0.5) << "marker " << ids[k] << " corner " << c << " at " << corners[k][c] << ", projected at " << truth[c];
    }
  }
  std::printf("%s: worst marker corner %.3f px\n", view.name.c_str(), worst);
  // The pose fit from those corners gives back the camera's place.
  std::vector<cv::Point3d> object;
  std::vector<cv::Point2d> image;
  for (size_t k = 0; k < ids.size(); ++k) {
    const auto truth3 = registration::marker_corners(ids[k]);
    for (size_t c = 0; c < 4; ++c) {
      object.push_back(truth3[c]);
      image.emplace_back(corners[k][c].x, corners[k][c].y);
    }
  }
  cv::Vec3d rvec, tvec;
  ASSERT_TRUE(cv::solvePnP(object, image, cv::Mat(scene.camera.camera_matrix), scene.camera.distortion, rvec, tvec, false, cv::SOLVEPNP_SQPNP));
  cv::solvePnPRefineLM(object, image, cv::Mat(scene.camera.camera_matrix), scene.camera.distortion, rvec, tvec);
  const cv::Point3d fitted = camera_centre({rvec, tvec});
  const cv::Point3d truth = camera_centre(scene.field_to_camera);
  EXPECT_LT(cv::norm(fitted - truth), 2.0) << "camera fitted at " << fitted << ", rendered at " << truth;
}

INSTANTIATE_TEST_SUITE_P(Cameras, MarkerViews, ::testing::ValuesIn(views()),
                         [](const ::testing::TestParamInfo<View>& p) { return p.param.name; });

double bilinear(const cv::Mat& grey32, cv::Point2d p) {
  const int i = static_cast<int>(std::floor(p.x)), j = static_cast<int>(std::floor(p.y));
  if (i < 0 || j < 0 || i + 1 >= grey32.cols || j + 1 >= grey32.rows) return -1.0;
  const double fx = p.x - i, fy = p.y - j;
  const auto g = [&](int y, int x) { return static_cast<double>(grey32.at<float>(y, x)); };
  return (g(j, i) * (1 - fx) + g(j, i + 1) * fx) * (1 - fy) + (g(j + 1, i) * (1 - fx) + g(j + 1, i + 1) * fx) * fy;
}

struct OutlineCase {
  std::string name;
  CameraModel camera;
  TablePose table_to_camera;
  PartKind kind;
  cv::Point2d centre;
  double rotation;
  double height;
};

void PrintTo(const OutlineCase& c, std::ostream* os) { *os << c.name; }

class OutlineViews : public ::testing::TestWithParam<OutlineCase> {};

// Along the top outline (away from its corners), the image's steepest edge across the projected
// outline is where the known camera puts it.
TEST_P(OutlineViews, TopOutlineProjectsOntoTheImageEdge) {
  const OutlineCase& c = GetParam();
  CameraSceneOptions options;
  options.camera = c.camera;
  options.table_to_camera = c.table_to_camera;
  options.mat = shared_mat();
  options.part = prism(part_outline_mm(c.kind, c.centre, c.rotation), c.height);
  options.noise_sigma = 0.0;
  const CameraScene scene = render_camera_scene(options);
  save("outline_" + c.name, scene.image);
  save("outline_surface_" + c.name, scene.surface * 60);
  cv::Mat grey;
  grey_of(scene.image).convertTo(grey, CV_32F);

  const std::vector<cv::Point2d>& outline = scene.top_outline_mm;
  const size_t n = outline.size();
  std::vector<double> errors;
  size_t unclean = 0;
  for (size_t e = 0; e < n; ++e) {
    const cv::Point2d a = outline[e], b = outline[(e + 1) % n];
    const cv::Point2d prev = outline[(e + n - 1) % n], next = outline[(e + 2) % n];
    const double length = cv::norm(b - a);
    const cv::Point2d dir = (b - a) / length;
    // Skip edges that meet their neighbours at a corner sharper than 20 degrees near the ends.
    const bool sharp_start = dir.dot((a - prev) / cv::norm(a - prev)) < std::cos(20.0 * std::numbers::pi / 180.0);
    const bool sharp_end = dir.dot((next - b) / cv::norm(next - b)) < std::cos(20.0 * std::numbers::pi / 180.0);
    for (double s = 0.0; s < length; s += 2.0) {
      if ((sharp_start && s < 4.0) || (sharp_end && s > length - 4.0)) continue;
      const cv::Point2d p = a + dir * s;
      const std::vector<cv::Point2d> q = project_points(
          scene.camera, scene.field_to_camera,
          {{p.x, p.y, c.height}, {p.x + dir.x * 0.2, p.y + dir.y * 0.2, c.height}});
      cv::Point2d tangent = q[1] - q[0];
      tangent /= cv::norm(tangent);
      const cv::Point2d normal(-tangent.y, tangent.x);
      // The edge is where the profile across it crosses halfway between the two sides' levels.
      if (bilinear(grey, q[0] + normal * 5.5) < 0 || bilinear(grey, q[0] - normal * 5.5) < 0) continue;
      const auto level = [&](double from, double to) {
        std::vector<double> v;
        for (double t = from; t <= to + 1e-9; t += 0.25) v.push_back(bilinear(grey, q[0] + normal * t));
        std::nth_element(v.begin(), v.begin() + static_cast<long>(v.size() / 2), v.end());
        return v[v.size() / 2];
      };
      const double left = level(-3.5, -2.0), right = level(2.0, 3.5);
      ASSERT_GT(std::abs(left - right), 20.0) << "no edge at the projection of field " << p << " (pixel " << q[0] << ")";
      // Only clean steps: where another edge (the field's border line, a wall's foot) comes within a
      // few pixels, the halfway crossing says nothing about this one.
      double spread = 0.0;
      for (const double side : {-1.0, 1.0}) {
        double lo = 1e9, hi = -1e9;
        for (double t = 1.25; t <= 5.0; t += 0.25) {
          const double g = bilinear(grey, q[0] + normal * (side * t));
          lo = std::min(lo, g);
          hi = std::max(hi, g);
        }
        spread = std::max(spread, hi - lo);
      }
      if (spread > 0.2 * std::abs(left - right)) {
        ++unclean;
        continue;
      }
      const double half = (left + right) / 2;
      double best_t = 10.0;
      for (double t = -2.0; t < 2.0; t += 0.01) {
        const double i0 = bilinear(grey, q[0] + normal * t) - half, i1 = bilinear(grey, q[0] + normal * (t + 0.01)) - half;
        if ((i0 <= 0) != (i1 <= 0)) {
          const double crossing = t + 0.01 * i0 / (i0 - i1);
          if (std::abs(crossing) < std::abs(best_t)) best_t = crossing;
        }
      }
      if (std::abs(best_t) > 0.6) std::printf("  edge off by %.2f px at field (%.1f, %.1f), pixel (%.1f, %.1f), sides %.0f | %.0f\n", best_t, p.x, p.y, q[0].x, q[0].y, left, right);
      errors.push_back(std::abs(best_t));
    }
  }
  ASSERT_GT(errors.size(), 200u);
  std::sort(errors.begin(), errors.end());
  const double p95 = errors[errors.size() * 95 / 100];
  EXPECT_LT(unclean, errors.size() / 5) << "too few clean edges to judge";
  std::printf("%s: %zu points (%zu next to another edge, skipped), median %.3f px, 95%% %.3f px, worst %.3f px\n", c.name.c_str(), errors.size(), unclean,
              errors[errors.size() / 2], p95, errors.back());
  EXPECT_LT(errors[errors.size() / 2], 0.15);
  EXPECT_LT(p95, 0.35);
  EXPECT_LT(errors.back(), 0.8);
}

INSTANTIATE_TEST_SUITE_P(
    Parts, OutlineViews,
    ::testing::Values(
        OutlineCase{"webcam_engine_block_150", webcam_1280x960(), pose_looking_down({200, -150, 700}, 5.0), PartKind::kEngineBlock, {205, -148}, 4.0, 150.0},
        OutlineCase{"webcam_off_centre_l_bracket_220", webcam_1280x960(), pose_looking_at({60, -40, 700}, {200, -150, 0}), PartKind::kLBracket, {230, -170}, -7.0, 220.0},
        OutlineCase{"12mp_plate_with_ears_40", camera_12mp(), pose_looking_down({190, -160, 750}, -4.0, 3.0, 1.5), PartKind::kPlateWithEars, {210, -140}, 10.0, 40.0},
        OutlineCase{"320x240_rounded_rectangle_100", camera_320x240(), pose_looking_down({200, -150, 700}, 2.0), PartKind::kRoundedRectangle, {200, -150}, 0.0, 100.0}),
    [](const ::testing::TestParamInfo<OutlineCase>& p) { return p.param.name; });

// A tall part right of the optical axis: its left wall faces the camera and shows between the
// base's and the top's outlines; its right wall is hidden under the top face. And the wall hides the
// mat behind it.
TEST(CameraScene, WallsShowOnTheSideFacingTheOpticalAxis) {
  CameraSceneOptions options;
  options.camera = webcam_1280x960();
  options.table_to_camera = pose_looking_down({150, -150, 700});
  options.mat = shared_mat();
  // A 160 x 120 mm block from x = 220 to 380, y = -210 to -90, 200 mm tall.
  options.part = prism({{220, -90}, {380, -90}, {380, -210}, {220, -210}}, 200.0);
  options.noise_sigma = 0.0;
  const CameraScene scene = render_camera_scene(options);
  save("walls_off_axis", scene.image);
  const auto surface_at = [&](cv::Point3d p) {
    const cv::Point2d q = project_points(scene.camera, scene.field_to_camera, {p})[0];
    return static_cast<Surface>(scene.surface.at<uchar>(static_cast<int>(std::lround(q.y)), static_cast<int>(std::lround(q.x))));
  };
  // Left wall (faces -X, toward the camera at x = 150): seen at every height.
  for (const double z : {10.0, 60.0, 100.0, 150.0, 190.0}) {
    EXPECT_EQ(surface_at({220, -150, z}), Surface::kWall) << "left wall at z = " << z;
  }
  // Right wall (faces +X, away): its points are covered by the top face, and so is the mat behind it
  // (the top's right edge at z = 200 hides the table out to x = 150 + 230 * 700 / 500 = 472).
  for (const double z : {10.0, 100.0, 190.0}) EXPECT_EQ(surface_at({380, -150, z}), Surface::kTop) << "right wall at z = " << z;
  for (const double x : {385.0, 420.0, 445.0}) EXPECT_EQ(surface_at({x, -150, 0}), Surface::kTop) << "mat at x = " << x;
  // On the near side the mat shows up to the wall's foot.
  EXPECT_EQ(surface_at({217, -150, 0}), Surface::kMat);
  // Top and bottom walls: the camera's y is the block's centre line, so both are seen edge-on only.
  EXPECT_EQ(surface_at({300, -91, 100}), Surface::kTop);
  EXPECT_EQ(surface_at({300, -209, 100}), Surface::kTop);
  // The wall is darker than the top face and lighter than the dark mat.
  const cv::Mat grey = grey_of(scene.image);
  const auto grey_at = [&](cv::Point3d p) {
    const cv::Point2d q = project_points(scene.camera, scene.field_to_camera, {p})[0];
    return grey.at<uchar>(static_cast<int>(std::lround(q.y)), static_cast<int>(std::lround(q.x)));
  };
  EXPECT_LT(grey_at({220, -150, 100}) + 40, grey_at({300, -150, 200}));
  // Straight down over the part's middle: no wall in sight anywhere.
  options.table_to_camera = pose_looking_down({300, -150, 700});
  const CameraScene above = render_camera_scene(options);
  save("walls_above", above.image);
  EXPECT_EQ(cv::countNonZero(above.surface == static_cast<uchar>(Surface::kWall)), 0);
  EXPECT_GT(cv::countNonZero(scene.surface == static_cast<uchar>(Surface::kWall)), 1000);
}

TEST(CameraScene, PosesPutTheCameraWhereAsked) {
  const TablePose straight = pose_looking_down({200, -150, 700});
  const cv::Point3d c = camera_centre(straight);
  EXPECT_NEAR(c.x, 200, 1e-9);
  EXPECT_NEAR(c.y, -150, 1e-9);
  EXPECT_NEAR(c.z, 700, 1e-9);
  const CameraModel camera = webcam_1280x960();
  const cv::Point2d pp(camera.camera_matrix(0, 2), camera.camera_matrix(1, 2));
  // Straight down: the nadir projects onto the principal point and +Y is up in the image.
  const std::vector<cv::Point2d> q = project_points(camera, straight, {{200, -150, 0}, {200, -100, 0}, {250, -150, 0}});
  EXPECT_LT(cv::norm(q[0] - pp), 1e-6);
  EXPECT_LT(q[1].y, q[0].y - 10);
  EXPECT_GT(q[2].x, q[0].x + 10);
  // Tilted 5 degrees toward +Y: the optical axis meets the table 700 tan 5 mm toward +Y.
  const double d = 700 * std::tan(5.0 * std::numbers::pi / 180.0);
  const TablePose tilted = pose_looking_down({200, -150, 700}, 5.0);
  EXPECT_LT(cv::norm(project_points(camera, tilted, {{200, -150 + d, 0}})[0] - pp), 1e-6);
  const TablePose tilted_x = pose_looking_down({200, -150, 700}, 0.0, 5.0);
  EXPECT_LT(cv::norm(project_points(camera, tilted_x, {{200 + d, -150, 0}})[0] - pp), 1e-6);
  // Aimed at a point: it projects onto the principal point.
  const TablePose aimed = pose_looking_at({50, -20, 650}, {210, -160, 0}, 7.0);
  EXPECT_LT(cv::norm(project_points(camera, aimed, {{210, -160, 0}})[0] - pp), 1e-6);
  // A turned mat: field -> camera maps a field point where the table point it lies on projects.
  const MatPlacement mat{{15, -5}, 10.0};
  const double a = 10.0 * std::numbers::pi / 180.0;
  const cv::Point3d field(100, -50, 0);
  const cv::Point3d table(std::cos(a) * 100 - std::sin(a) * -50 + 15, std::sin(a) * 100 + std::cos(a) * -50 - 5, 0);
  EXPECT_LT(cv::norm(project_points(camera, field_to_camera(straight, mat), {field})[0] -
                     project_points(camera, straight, {table})[0]), 1e-6);
}

ChessboardOptions board() { return {}; }

TEST(CameraScene, ChessboardCornersAreFoundAtTheirProjections) {
  const CameraModel camera = webcam_1280x960();
  const ChessboardView view = render_chessboard_view(
      camera, board_pose_in_view(camera, board(), {400, 300}, 600, 20, -15, 8), board());
  save("chessboard", view.image);
  ASSERT_TRUE(view.all_visible);
  std::vector<cv::Point2f> corners;
  ASSERT_TRUE(cv::findChessboardCornersSB(grey_of(view.image), board().inner_corners, corners));
  ASSERT_EQ(corners.size(), view.image_points.size());
  // findChessboardCornersSB may start from either end of the board.
  if (cv::norm(corners.front() - view.image_points.front()) > cv::norm(corners.front() - view.image_points.back())) {
    std::reverse(corners.begin(), corners.end());
  }
  double worst = 0.0;
  for (size_t i = 0; i < corners.size(); ++i) worst = std::max(worst, static_cast<double>(cv::norm(corners[i] - view.image_points[i])));
  std::printf("chessboard: worst corner %.3f px\n", worst);
  EXPECT_LT(worst, 0.2);
}

TEST(CameraScene, ChessboardViewsCalibrateBackToTheCamera) {
  const CameraModel camera = webcam_1280x960();
  std::vector<std::vector<cv::Point3f>> object;
  std::vector<std::vector<cv::Point2f>> image;
  const struct { cv::Point2d at; double distance, tilt_x, tilt_y, roll; } poses[] = {
      {{640, 480}, 650, 0, 0, 0},     {{300, 250}, 550, 25, -20, 5},  {{980, 250}, 550, 20, 25, -8},
      {{300, 720}, 550, -25, -20, 3}, {{980, 720}, 550, -20, 25, 10}, {{640, 480}, 500, 35, 0, 0},
      {{640, 480}, 500, 0, 35, 90},   {{450, 480}, 700, -30, 10, -5}, {{830, 480}, 700, 10, -30, 4},
      {{640, 250}, 600, 30, 5, 0},    {{640, 720}, 600, -30, -5, 180}, {{200, 480}, 600, 5, -35, 2},
  };
  int seed = 1;
  for (const auto& p : poses) {
    ChessboardOptions options = board();
    options.seed = static_cast<uint64_t>(seed++);
    options.jpeg_quality = 90;
    const ChessboardView view = render_chessboard_view(
        camera, board_pose_in_view(camera, options, p.at, p.distance, p.tilt_x, p.tilt_y, p.roll), options);
    if (seed == 3) save("chessboard_calibration_view", view.image);
    ASSERT_TRUE(view.all_visible) << "view " << seed - 1;
    std::vector<cv::Point2f> corners;
    ASSERT_TRUE(cv::findChessboardCornersSB(grey_of(view.image), options.inner_corners, corners)) << "view " << seed - 1;
    if (cv::norm(corners.front() - view.image_points.front()) > cv::norm(corners.front() - view.image_points.back())) {
      std::reverse(corners.begin(), corners.end());
    }
    object.push_back(view.object_points);
    image.push_back(corners);
  }
  cv::Mat k, d;
  std::vector<cv::Mat> rvecs, tvecs;
  const double rms = cv::calibrateCamera(object, image, camera.image_size, k, d, rvecs, tvecs);
  std::printf("calibration: rms %.3f px, fx %.2f fy %.2f cx %.2f cy %.2f, k1 %.4f\n", rms, k.at<double>(0, 0),
              k.at<double>(1, 1), k.at<double>(0, 2), k.at<double>(1, 2), d.at<double>(0));
  EXPECT_LT(rms, 0.3);
  EXPECT_NEAR(k.at<double>(0, 0), camera.camera_matrix(0, 0), 0.005 * camera.camera_matrix(0, 0));
  EXPECT_NEAR(k.at<double>(1, 1), camera.camera_matrix(1, 1), 0.005 * camera.camera_matrix(1, 1));
  EXPECT_NEAR(k.at<double>(0, 2), camera.camera_matrix(0, 2), 3.0);
  EXPECT_NEAR(k.at<double>(1, 2), camera.camera_matrix(1, 2), 3.0);
}

TEST(CameraScene, RefusesWhatItCannotRender) {
  CameraSceneOptions options;
  options.camera = camera_320x240();
  options.table_to_camera = pose_looking_down({200, -150, 700});
  options.mat = shared_mat();
  EXPECT_NO_THROW(render_camera_scene(options));
  CameraSceneOptions no_mat = options;
  no_mat.mat = MatTexture{};
  EXPECT_THROW(render_camera_scene(no_mat), std::invalid_argument);
  CameraSceneOptions wrong_scale = options;
  wrong_scale.mat.px_per_mm = 5.0;
  EXPECT_THROW(render_camera_scene(wrong_scale), std::invalid_argument);
  CameraSceneOptions too_tall = options;
  too_tall.part = prism(part_outline_mm(PartKind::kRoundedRectangle, {200, -150}, 0), 700.0);
  EXPECT_THROW(render_camera_scene(too_tall), std::invalid_argument);
  CameraSceneOptions crossed = options;
  crossed.part = prism({{0, 0}, {100, -100}, {100, 0}, {0, -100}}, 50.0);
  EXPECT_THROW(render_camera_scene(crossed), std::invalid_argument);
  CameraSceneOptions thin_prism = options;
  thin_prism.camera.distortion = cv::Mat::zeros(1, 14, CV_64F);
  EXPECT_THROW(render_camera_scene(thin_prism), std::invalid_argument);
  CameraSceneOptions below = options;
  below.table_to_camera = pose_looking_down({200, -150, -100});
  EXPECT_THROW(render_camera_scene(below), std::invalid_argument);
}

}  // namespace
}  // namespace autoseal::scene
