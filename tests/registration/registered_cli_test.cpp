// sealcal check and sealpath --camera as programs, on renders through a known camera: the mat as
// `sealcal mat` prints it, found by `sealcal check`; the registered codes file and its headers; each
// refusal with its exit code and nothing left behind.
#include <gtest/gtest.h>

#include "autoseal/testing/program_dir.h"

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <sys/wait.h>
#include <unistd.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "autoseal/codes_file.h"
#include "autoseal/registration/camera_file.h"
#include "autoseal/registration/field_mat.h"
#include "autoseal/registration/field_mat_drawing.h"
#include "autoseal/registration/machine_placement.h"
#include "scene/camera_scene.h"
#include "scene/scene.h"

namespace autoseal::registration {
namespace {

namespace fs = std::filesystem;

class RegisteredCli : public ::testing::Test {
 protected:
  int run(const std::string& program, const std::string& args) { return folder_.run(program, args); }
  std::string read(const std::string& name) { return folder_.read(name); }
  std::string file(const std::string& name) const { return folder_.file(name); }

  // A 150 mm part on the mat under the webcam, off to the field's side and tilted; the photo and
  // the true camera as camera.yml (what a good calibration gives).
  scene::CameraScene shoot(const scene::MatTexture& mat, double height = 150.0) {
    scene::CameraSceneOptions o;
    o.camera = scene::webcam_1280x960();
    o.table_to_camera = scene::pose_looking_at({60, -40, 700}, {200, -150, 0});
    o.mat = mat;
    scene::PrismPart part;
    part.outline_mm = scene::part_outline_mm(scene::PartKind::kChamferedCover, {205, -150}, 6);
    part.height_mm = height;
    o.part = part;
    scene::CameraScene s = scene::render_camera_scene(o);
    cv::imwrite(file("photo.png"), s.image);
    CameraFile camera;
    camera.model = s.camera;
    camera.model.avg_reprojection_error = 0.2;
    write_camera_file(file("camera.yml"), camera);
    return s;
  }

  autoseal::testing::ProgramDir folder_{"registered_cli"};
};

TEST_F(RegisteredCli, TheMatAsSealcalPrintsItIsFoundBySealcalCheck) {
  ASSERT_EQ(run(SEALCAL_EXE, "mat -o " + file("mat.png") + " --dpi 150"), 0) << read("stderr");
  const cv::Mat printed = cv::imread(file("mat.png"), cv::IMREAD_GRAYSCALE);
  ASSERT_FALSE(printed.empty());
  const scene::CameraScene s = shoot({printed, 150 / 25.4});
  ASSERT_EQ(run(SEALCAL_EXE, "check " + file("photo.png") + " --camera " + file("camera.yml") + " -o " + file("check.png")), 0)
      << read("stderr");
  const std::string text = read("stdout");
  EXPECT_NE(text.find("4 of 4 markers found"), std::string::npos) << text;
  const cv::Point3d centre = scene::camera_centre(s.field_to_camera);
  const size_t at = text.find("camera: ");
  ASSERT_NE(at, std::string::npos) << text;
  EXPECT_NEAR(std::atof(text.c_str() + at + 8), centre.z, 3.0) << text;
  EXPECT_FALSE(cv::imread(file("check.png")).empty());
}

TEST_F(RegisteredCli, CheckNamesTheMissingMarkersAndExits8) {
  scene::CameraScene s = shoot({draw_field_mat(4.0), 4.0});
  // Markers 1 and 2 covered (a rag, a hand): painted over in the photo.
  for (const int id : {1, 2}) {
    const auto c = marker_corners(id);
    const auto px = scene::project_points(s.camera, s.field_to_camera,
                                          {{c[0].x - 8, c[0].y + 8, 0}, {c[2].x + 8, c[2].y - 8, 0}});
    cv::rectangle(s.image, cv::Rect(cv::Point(px[0]), cv::Point(px[1])), cv::Scalar(40, 40, 40), cv::FILLED);
  }
  cv::imwrite(file("covered.png"), s.image);
  EXPECT_EQ(run(SEALCAL_EXE, "check " + file("covered.png") + " --camera " + file("camera.yml")), 8);
  EXPECT_NE(read("stdout").find("missing id 1, 2"), std::string::npos) << read("stdout");
  EXPECT_NE(read("stderr").find("registration failed"), std::string::npos) << read("stderr");
  EXPECT_EQ(run(SEALPATH_EXE, file("covered.png") + " --camera " + file("camera.yml") + " --part-height 150 -o " +
                                  file("codes.txt")),
            8);
  EXPECT_NE(read("stderr").find("missing ids 1, 2"), std::string::npos) << read("stderr");
  EXPECT_FALSE(fs::exists(file("codes.txt")));
}

TEST_F(RegisteredCli, SealpathWritesTheRegisteredHeadersAndThePathAtTheTopFace) {
  const scene::CameraScene s = shoot({draw_field_mat(4.0), 4.0});
  ASSERT_EQ(run(SEALPATH_EXE, file("photo.png") + " --camera " + file("camera.yml") + " --part-height 150 -o " +
                                  file("codes.txt") + " --overlay " + file("overlay.png") + " --json " + file("path.json")),
            0)
      << read("stderr");
  const CodesFile codes = read_codes_file(file("codes.txt"));
  EXPECT_EQ(codes.frame, PathFrame::kField);
  EXPECT_EQ(codes.registration, "mat-aruco");
  EXPECT_EQ(codes.part_height_mm, 150.0);
  EXPECT_EQ(codes.camera_rms_px, 0.2);
  ASSERT_TRUE(codes.fiducial_rms_px.has_value());
  EXPECT_LT(*codes.fiducial_rms_px, 1.0);
  EXPECT_FALSE(codes.mm_per_px.has_value()) << "a registered photo has no single scale";
  EXPECT_FALSE(codes.start_machine_mm.has_value());
  // The codes integrated from start_mm follow the top outline.
  std::vector<cv::Point2d> path;
  cv::Point2d p(codes.start_mm->x, codes.start_mm->y);
  for (const DirectionCode code : codes.codes) {
    path.push_back(p);
    const StepDelta d = delta_of(code);
    p += cv::Point2d(d.dx, d.dy) * *codes.step_mm;
  }
  EXPECT_NEAR(p.x, codes.start_mm->x, 1e-9) << "closed";
  EXPECT_LT(scene::hausdorff_mm(path, s.top_outline_mm), 1.3);
  EXPECT_FALSE(cv::imread(file("overlay.png")).empty());
}

TEST_F(RegisteredCli, WithMachineYmlTheCodesAreOnTheMachinesLattice) {
  const scene::CameraScene s = shoot({draw_field_mat(4.0), 4.0});
  std::vector<TaughtPoint> taught;
  const double a = -1.2 * CV_PI / 180;
  for (int id = 0; id < FieldMat::kMarkerCount; ++id) {
    const cv::Point2d f(FieldMat::kMarkerCentre[static_cast<size_t>(id)][0], FieldMat::kMarkerCentre[static_cast<size_t>(id)][1]);
    taught.push_back({id, f, {std::cos(a) * f.x - std::sin(a) * f.y + 52.5, std::sin(a) * f.x + std::cos(a) * f.y + 355.0}});
  }
  const MachinePlacement placement = fit_field_to_machine(taught);
  write_machine_file(file("machine.yml"), placement);
  ASSERT_EQ(run(SEALPATH_EXE, file("photo.png") + " --camera " + file("camera.yml") + " --part-height 150 --machine " +
                                  file("machine.yml") + " -o " + file("codes.txt")),
            0)
      << read("stderr");
  const CodesFile codes = read_codes_file(file("codes.txt"));
  EXPECT_EQ(codes.frame, PathFrame::kMachine);
  ASSERT_TRUE(codes.start_machine_mm.has_value());
  EXPECT_NEAR(std::remainder(codes.start_machine_mm->x, 1.25), 0.0, 1e-9) << "a machine lattice point";
  EXPECT_NEAR(std::remainder(codes.start_machine_mm->y, 1.25), 0.0, 1e-9);
  const cv::Point2d start_field = placement.to_field({codes.start_machine_mm->x, codes.start_machine_mm->y});
  EXPECT_NEAR(codes.start_mm->x, start_field.x, 0.0005) << "written to 0.001 mm";
  EXPECT_NEAR(codes.start_mm->y, start_field.y, 0.0005);
  std::vector<cv::Point2d> path, truth;
  cv::Point2d p(codes.start_machine_mm->x, codes.start_machine_mm->y);
  for (const DirectionCode code : codes.codes) {
    path.push_back(p);
    const StepDelta d = delta_of(code);
    p += cv::Point2d(d.dx, d.dy) * *codes.step_mm;
  }
  for (const cv::Point2d& t : s.top_outline_mm) truth.push_back(placement.to_machine(t));
  EXPECT_LT(scene::hausdorff_mm(path, truth), 1.3) << "in machine mm";
}

TEST_F(RegisteredCli, BadRegistrationInputsAreRefusedWithTheirExitCodesAndNothingWritten) {
  shoot({draw_field_mat(4.0), 4.0});
  const std::string photo = file("photo.png");
  const std::string out = " -o " + file("codes.txt") + " --json " + file("path.json");
  struct Case {
    std::string args;
    int code;
    std::string says;
  };
  std::ofstream(file("broken.yml")) << "%YAML:1.0\n---\nimage_width: 1280\n";
  std::ofstream(file("bad_machine.yml")) << "%YAML:1.0\n---\nscale: 1\n";
  cv::Mat small;
  cv::resize(cv::imread(photo), small, cv::Size(640, 480));
  cv::imwrite(file("small.png"), small);
  const std::vector<Case> cases = {
      {photo + " --camera " + file("camera.yml") + out, 2, "--part-height"},
      {photo + " --camera " + file("camera.yml") + " --part-height -5" + out, 2, ">= 0"},
      {photo + " --camera " + file("camera.yml") + " --part-height 900" + out, 2, "camera's height"},
      {photo + " --camera " + file("camera.yml") + " --part-height 150 --field 400x300" + out, 2, "--field"},
      {photo + " --camera " + file("camera.yml") + " --part-height 150 --method paper" + out, 2, "paper"},
      {photo + " --machine " + file("bad_machine.yml") + out, 2, "--camera"},
      {photo + " --camera " + file("missing.yml") + " --part-height 150" + out, 9, "missing.yml"},
      {photo + " --camera " + file("broken.yml") + " --part-height 150" + out, 9, "camera_matrix"},
      {photo + " --camera " + file("camera.yml") + " --part-height 150 --machine " + file("bad_machine.yml") + out, 9,
       "field_to_machine"},
      {file("small.png") + " --camera " + file("camera.yml") + " --part-height 150" + out, 8, "640 x 480"},
  };
  for (const Case& c : cases) {
    EXPECT_EQ(run(SEALPATH_EXE, c.args), c.code) << c.args << "\n" << read("stderr");
    EXPECT_NE(read("stderr").find(c.says), std::string::npos) << c.args << "\n" << read("stderr");
    EXPECT_FALSE(fs::exists(file("codes.txt"))) << c.args;
    EXPECT_FALSE(fs::exists(file("path.json"))) << c.args;
  }
}

}  // namespace
}  // namespace autoseal::registration
