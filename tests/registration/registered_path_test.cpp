// sealpath's registered chain on renders through known cameras: the mat's markers, the table's pose,
// the top face's outline at its height, in field mm and in machine mm.
#include "autoseal/registration/registered_path.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <string>

#include <opencv2/imgcodecs.hpp>

#include "autoseal/registration/field_mat.h"
#include "autoseal/registration/field_mat_drawing.h"
#include "scene/camera_scene.h"
#include "scene/scene.h"

namespace autoseal::registration {
namespace {

scene::MatTexture mat_texture(double px_per_mm) { return {draw_field_mat(px_per_mm), px_per_mm}; }

struct Shot {
  scene::CameraScene scene;
  RegisteredOptions options;
};

Shot shot(const CameraModel& camera, const TablePose& pose, scene::PartKind kind, double height, cv::Point2d centre,
          double rotation_deg, double texture_px_per_mm) {
  scene::CameraSceneOptions o;
  o.camera = camera;
  o.table_to_camera = pose;
  o.mat = mat_texture(texture_px_per_mm);
  scene::PrismPart part;
  part.outline_mm = scene::part_outline_mm(kind, centre, rotation_deg);
  part.height_mm = height;
  o.part = part;
  Shot s{scene::render_camera_scene(o), {}};
  s.options.part_height_mm = height;
  return s;
}

// The robot's path as points in mm of its own frame: the lattice times the step.
std::vector<cv::Point2d> path_mm(const vision::SealpathResult& r) {
  std::vector<cv::Point2d> points;
  for (const vision::LatticePoint& q : r.lattice) points.push_back(cv::Point2d(q) * r.step_mm);
  return points;
}

std::vector<cv::Point2d> in_machine(const MachinePlacement& placement, const std::vector<cv::Point2d>& field) {
  std::vector<cv::Point2d> out;
  for (const cv::Point2d& p : field) out.push_back(placement.to_machine(p));
  return out;
}

void save_if_asked(const std::string& name, const cv::Mat& image) {
  if (const char* dir = std::getenv("AUTOSEAL_TEST_IMAGES")) cv::imwrite(std::string(dir) + "/" + name, image);
}

TEST(RegisteredPath, ATallPartUnderATiltedWebcamComesOutAtItsTopOutline) {
  const CameraModel camera = scene::webcam_1280x960();
  const Shot s = shot(camera, scene::pose_looking_down({230, -170, 700}, 4, -3), scene::PartKind::kEngineBlock, 150,
                      {190, -150}, 8, 4.0);
  save_if_asked("registered_webcam.png", s.scene.image);
  const RegisteredResult r = run_registered_sealpath(s.scene.image, camera, s.options, std::nullopt);
  EXPECT_EQ(r.fit.markers_used, 4);
  EXPECT_LT(r.fit.rms_px, 0.5);
  EXPECT_NEAR(r.fit.camera_mm.z, 700, 3);
  const double error = scene::hausdorff_mm(path_mm(r.field), s.scene.top_outline_mm);
  EXPECT_LT(error, 1.3) << "the path's Hausdorff distance from the true top outline";
  std::printf("webcam, engine block 150 mm: path %.2f mm, outline %.2f mm\n", error,
              scene::hausdorff_mm(r.field.outline_mm, s.scene.top_outline_mm));
}

// Cameras from the webcam to 12 MP, above the field and off to its side, parts 40 to 220 mm tall.
struct SceneCase {
  const char* name;
  CameraModel (*camera)();
  cv::Point3d camera_mm;
  cv::Point3d aim_mm;
  scene::PartKind part;
  double height;
  cv::Point2d centre;
  double rotation;
};

class RegisteredScenes : public ::testing::TestWithParam<SceneCase> {};

TEST_P(RegisteredScenes, TheTopOutlineIsWithin1p3mm) {
  const SceneCase& c = GetParam();
  const CameraModel camera = c.camera();
  const Shot s = shot(camera, scene::pose_looking_at(c.camera_mm, c.aim_mm), c.part, c.height, c.centre, c.rotation,
                      camera.image_size.width > 2000 ? 10.0 : 4.0);
  save_if_asked(std::string(c.name) + ".png", s.scene.image);
  const RegisteredResult r = run_registered_sealpath(s.scene.image, camera, s.options, std::nullopt);
  const double error = scene::hausdorff_mm(path_mm(r.field), s.scene.top_outline_mm);
  EXPECT_LT(error, 1.3) << c.name;
  std::printf("%s: path %.2f mm\n", c.name, error);
  EXPECT_LT(r.fit.rms_px, 1.0);
}

INSTANTIATE_TEST_SUITE_P(
    Cameras, RegisteredScenes,
    ::testing::Values(
        SceneCase{"webcam_off_centre_220", scene::webcam_1280x960, {-120, -150, 650}, {200, -150, 0},
                  scene::PartKind::kChamferedCover, 220, {210, -150}, -5},
        SceneCase{"webcam_low_40", scene::webcam_1280x960, {200, 80, 550}, {200, -150, 0},
                  scene::PartKind::kLBracket, 40, {200, -150}, 12},
        SceneCase{"mp12_off_centre_120", scene::camera_12mp, {420, -380, 800}, {200, -150, 0},
                  scene::PartKind::kPlateWithEars, 120, {200, -150}, 20},
        SceneCase{"mp12_above_180", scene::camera_12mp, {200, -150, 900}, {200, -150, 0},
                  scene::PartKind::kEngineBlock, 180, {195, -150}, -3}),
    [](const ::testing::TestParamInfo<SceneCase>& p) { return std::string(p.param.name); });

// A mat lying turned and shifted on the machine: the path is on the machine's lattice (anchored at
// machine zero, stepped along the machine's axes) and follows the top outline in machine mm.
TEST(RegisteredPath, WithTheMatsPlaceOnTheMachineThePathIsOnTheMachinesLattice) {
  const CameraModel camera = scene::webcam_1280x960();
  const Shot s = shot(camera, scene::pose_looking_down({200, -150, 680}, 3, 2), scene::PartKind::kPlateWithEars, 90,
                      {200, -150}, 0, 4.0);
  std::vector<TaughtPoint> taught;
  const double a = 1.5 * CV_PI / 180;
  for (int id = 0; id < FieldMat::kMarkerCount; ++id) {
    const cv::Point2d f(FieldMat::kMarkerCentre[static_cast<size_t>(id)][0], FieldMat::kMarkerCentre[static_cast<size_t>(id)][1]);
    taught.push_back({id, f, {std::cos(a) * f.x - std::sin(a) * f.y + 47.3, std::sin(a) * f.x + std::cos(a) * f.y + 361.9}});
  }
  const MachinePlacement placement = fit_field_to_machine(taught);
  const RegisteredResult r = run_registered_sealpath(s.scene.image, camera, s.options, placement);
  ASSERT_TRUE(r.placement.has_value());
  const auto truth_machine = in_machine(placement, s.scene.top_outline_mm);
  const double machine_error = scene::hausdorff_mm(path_mm(r.machine), truth_machine);
  EXPECT_LT(machine_error, 1.3) << "in machine mm";
  EXPECT_LT(scene::hausdorff_mm(path_mm(r.field), s.scene.top_outline_mm), 1.3) << "in field mm";
  std::printf("machine frame, mat turned 1.5 deg: path %.2f mm\n", machine_error);
  // The start is a machine lattice point, and start_field_mm is the same point in the field frame.
  const cv::Point2d start = r.machine.start_mm;
  EXPECT_NEAR(std::remainder(start.x, 1.25), 0.0, 1e-9);
  EXPECT_NEAR(std::remainder(start.y, 1.25), 0.0, 1e-9);
  EXPECT_NEAR(cv::norm(placement.to_machine(r.start_field_mm) - start), 0.0, 1e-9);
}

TEST(RegisteredPath, WithoutThePartsHeightThePathIsTensOfMillimetresWrong) {
  const CameraModel camera = scene::webcam_1280x960();
  Shot s = shot(camera, scene::pose_looking_down({200, -150, 700}), scene::PartKind::kRoundedRectangle, 150,
                {200, -150}, 0, 4.0);
  s.options.part_height_mm = 0.0;
  const RegisteredResult flat = run_registered_sealpath(s.scene.image, camera, s.options, std::nullopt);
  EXPECT_GT(scene::hausdorff_mm(path_mm(flat.field), s.scene.top_outline_mm), 20.0);
}

}  // namespace
}  // namespace autoseal::registration
