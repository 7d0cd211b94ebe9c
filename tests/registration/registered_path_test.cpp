// sealpath's registered chain on renders through known cameras: the mat's markers, the table's pose,
// the top face's outline at its height, in field mm and in machine mm.
#include "autoseal/registration/registered_path.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <string>

#include <opencv2/imgcodecs.hpp>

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
  const double error = scene::hausdorff_mm(r.field.outline_mm, s.scene.top_outline_mm);
  EXPECT_LT(error, 1.3) << "Hausdorff from the true top outline";
  std::printf("webcam, engine block 150 mm: %.2f mm\n", error);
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
  const double error = scene::hausdorff_mm(r.field.outline_mm, s.scene.top_outline_mm);
  EXPECT_LT(error, 1.3) << c.name;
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

TEST(RegisteredPath, WithoutThePartsHeightThePathIsTensOfMillimetresWrong) {
  const CameraModel camera = scene::webcam_1280x960();
  Shot s = shot(camera, scene::pose_looking_down({200, -150, 700}), scene::PartKind::kRoundedRectangle, 150,
                {200, -150}, 0, 4.0);
  s.options.part_height_mm = 0.0;
  const RegisteredResult flat = run_registered_sealpath(s.scene.image, camera, s.options, std::nullopt);
  EXPECT_GT(scene::hausdorff_mm(flat.field.outline_mm, s.scene.top_outline_mm), 20.0);
}

}  // namespace
}  // namespace autoseal::registration
