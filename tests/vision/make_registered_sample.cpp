// make_registered_sample: renders a registered sample scene through a known webcam-like camera: a tall
// engine-block-like part on the field mat, seen from a camera mounted off the field's centre (so its
// side walls show), the chessboard photos a user would calibrate that camera from, and the truth.
//   OUT_DIR/photo.jpg           the job photo (1280 x 960, JPEG)
//   OUT_DIR/truth.yml           the camera (camera.yml's keys), the poses, the mat's placement, the
//                               part's height and its top outline in field mm (z = part_height_mm)
//   OUT_DIR/outline.csv         the top outline, field mm (X right, Y up), closed, clockwise
//   OUT_DIR/calibration/board_NN.jpg  14 views of a 9 x 6, 25 mm chessboard through the same camera
//   OUT_DIR/machine.yml         where the mat lies on sealsim's default 500 x 400 mm machine: turned
//                               0.8 degrees, field (0, 0) at machine (48, 352) mm; the fit of the
//                               four marker centres there, what `sealcal teach` writes for that mat
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <string>
#include <system_error>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "autoseal/registration/field_mat.h"
#include "autoseal/registration/machine_placement.h"
#include "scene/camera_scene.h"
#include "scene/scene.h"

namespace {

using namespace autoseal::scene;

bool write_jpeg(const std::filesystem::path& path, const cv::Mat& image, int quality) {
  std::vector<uchar> bytes;
  if (!cv::imencode(".jpg", image, bytes, {cv::IMWRITE_JPEG_QUALITY, quality, cv::IMWRITE_JPEG_OPTIMIZE, 1})) return false;
  std::ofstream out(path, std::ios::binary);
  out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  return static_cast<bool>(out);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: make_registered_sample OUT_DIR\n");
    return 2;
  }
  const std::filesystem::path dir(argv[1]);
  std::error_code error;
  std::filesystem::create_directories(dir / "calibration", error);
  if (error) {
    std::fprintf(stderr, "make_registered_sample: cannot create %s: %s\n", (dir / "calibration").c_str(), error.message().c_str());
    return 1;
  }

  const CameraModel camera = webcam_1280x960();
  const cv::Point2d centre(202.0, -147.0);
  const double rotation_deg = 4.0;
  CameraSceneOptions options;
  options.camera = camera;
  // Mounted beyond the field's top-left corner, aimed a little past the field's centre.
  options.table_to_camera = pose_looking_at({45.0, -20.0, 700.0}, {215.0, -160.0, 0.0}, 1.5);
  options.mat = field_mat_texture(8.0);
  options.mat_placement = MatPlacement{{6.0, -4.0}, 1.2};
  PrismPart part;
  part.outline_mm = part_outline_mm(PartKind::kEngineBlock, centre, rotation_deg);
  part.height_mm = 150.0;
  // Four cylinder bores in the deck, where scene.cpp's engine block has its holes.
  const double a = rotation_deg * std::numbers::pi / 180.0;
  for (const double x : {-84.0, -28.0, 28.0, 84.0}) {
    part.bores.push_back({{centre.x + std::cos(a) * x - std::sin(a) * 12.0, centre.y + std::sin(a) * x + std::cos(a) * 12.0}, 23.0});
  }
  options.part = part;
  options.noise_sigma = 2.5;
  options.seed = 2026;
  const CameraScene scene = render_camera_scene(options);
  // Every marker corner must be seen on the mat, not hidden by the part.
  for (int id = 0; id < autoseal::registration::FieldMat::kMarkerCount; ++id) {
    const auto corners = autoseal::registration::marker_corners(id);
    for (const cv::Point2d& q : project_points(camera, scene.field_to_camera, {corners.begin(), corners.end()})) {
      const cv::Point px(static_cast<int>(std::lround(q.x)), static_cast<int>(std::lround(q.y)));
      if (!cv::Rect(0, 0, camera.image_size.width, camera.image_size.height).contains(px) ||
          scene.surface.at<uchar>(px) != static_cast<uchar>(Surface::kMat)) {
        std::fprintf(stderr, "make_registered_sample: marker %d is not fully in sight\n", id);
        return 1;
      }
    }
  }
  if (!write_jpeg(dir / "photo.jpg", scene.image, 90)) {
    std::fprintf(stderr, "make_registered_sample: cannot write %s\n", (dir / "photo.jpg").c_str());
    return 1;
  }

  {
    cv::FileStorage truth((dir / "truth.yml").string(), cv::FileStorage::WRITE);
    if (!truth.isOpened()) {
      std::fprintf(stderr, "make_registered_sample: cannot write %s\n", (dir / "truth.yml").c_str());
      return 1;
    }
    truth.writeComment("The true camera and scene of photo.jpg (rendered by tests/vision/make_registered_sample)");
    truth << "camera_matrix" << cv::Mat(scene.camera.camera_matrix);
    truth << "distortion_coefficients" << scene.camera.distortion;
    truth << "image_width" << scene.camera.image_size.width;
    truth << "image_height" << scene.camera.image_size.height;
    truth.writeComment("field frame -> camera (OpenCV rvec/tvec, mm): what a fit of the mat's markers recovers");
    truth << "field_to_camera_rvec" << cv::Mat(scene.field_to_camera.rvec);
    truth << "field_to_camera_tvec" << cv::Mat(scene.field_to_camera.tvec);
    truth << "table_to_camera_rvec" << cv::Mat(scene.table_to_camera.rvec);
    truth << "table_to_camera_tvec" << cv::Mat(scene.table_to_camera.tvec);
    const cv::Point3d c = camera_centre(scene.field_to_camera);
    truth << "camera_centre_field_mm" << cv::Mat(cv::Vec3d(c.x, c.y, c.z));
    truth.writeComment("the mat on the table: p_table = Rz(rotation) p_field + translation");
    truth << "mat_rotation_deg" << scene.mat_placement.rotation_deg;
    truth << "mat_translation_mm" << cv::Mat(cv::Vec2d(scene.mat_placement.translation_mm.x, scene.mat_placement.translation_mm.y));
    truth << "part_height_mm" << scene.part_height_mm;
    cv::Mat outline(static_cast<int>(scene.top_outline_mm.size()), 2, CV_64F);
    for (size_t i = 0; i < scene.top_outline_mm.size(); ++i) {
      outline.at<double>(static_cast<int>(i), 0) = scene.top_outline_mm[i].x;
      outline.at<double>(static_cast<int>(i), 1) = scene.top_outline_mm[i].y;
    }
    truth.writeComment("the top face's outline, field mm at z = part_height_mm, closed, clockwise");
    truth << "top_outline_mm" << outline;
  }
  {
    std::ofstream csv(dir / "outline.csv");
    csv << "# true top outline of photo.jpg: field frame mm (X right, Y up) at z = " << scene.part_height_mm
        << " mm, closed, clockwise\n";
    csv << "x_mm,y_mm\n";
    char line[64];
    for (const cv::Point2d& p : scene.top_outline_mm) {
      std::snprintf(line, sizeof line, "%.4f,%.4f\n", p.x, p.y);
      csv << line;
    }
    if (!csv) {
      std::fprintf(stderr, "make_registered_sample: cannot write %s\n", (dir / "outline.csv").c_str());
      return 1;
    }
  }

  {
    using autoseal::registration::FieldMat;
    std::vector<autoseal::registration::TaughtPoint> taught;
    const double turn = 0.8 * std::numbers::pi / 180.0;
    for (int id = 0; id < FieldMat::kMarkerCount; ++id) {
      const cv::Point2d f(FieldMat::kMarkerCentre[static_cast<size_t>(id)][0], FieldMat::kMarkerCentre[static_cast<size_t>(id)][1]);
      taught.push_back({id, f, {std::cos(turn) * f.x - std::sin(turn) * f.y + 48.0, std::sin(turn) * f.x + std::cos(turn) * f.y + 352.0}});
    }
    autoseal::registration::write_machine_file(dir / "machine.yml", autoseal::registration::fit_field_to_machine(taught));
  }

  // Calibration views: the board held at different places, distances and tilts, as a user would.
  const struct { cv::Point2d at; double distance, tilt_x, tilt_y, roll; } views[] = {
      {{640, 480}, 650, 0, 0, 0},      {{300, 250}, 550, 25, -20, 5},  {{980, 250}, 550, 20, 25, -8},
      {{300, 720}, 550, -25, -20, 3},  {{980, 720}, 550, -20, 25, 10}, {{640, 480}, 500, 35, 0, 0},
      {{640, 480}, 500, 0, 35, 90},    {{450, 480}, 700, -30, 10, -5}, {{830, 480}, 700, 10, -30, 4},
      {{640, 250}, 600, 30, 5, 0},     {{640, 720}, 600, -30, -5, 180}, {{200, 480}, 600, 5, -35, 2},
      {{1080, 480}, 600, -5, 35, -3},  {{640, 480}, 800, 15, 15, 45},
  };
  int n = 0;
  for (const auto& v : views) {
    ChessboardOptions board;
    board.seed = static_cast<uint64_t>(100 + n);
    board.noise_sigma = 2.5;
    const ChessboardView view =
        render_chessboard_view(camera, board_pose_in_view(camera, board, v.at, v.distance, v.tilt_x, v.tilt_y, v.roll), board);
    char name[32];
    std::snprintf(name, sizeof name, "board_%02d.jpg", ++n);
    if (!view.all_visible) {
      std::fprintf(stderr, "make_registered_sample: %s would not show every inner corner\n", name);
      return 1;
    }
    if (!write_jpeg(dir / "calibration" / name, view.image, 90)) {
      std::fprintf(stderr, "make_registered_sample: cannot write %s\n", (dir / "calibration" / name).c_str());
      return 1;
    }
  }
  const cv::Point3d c = camera_centre(scene.field_to_camera);
  std::printf("make_registered_sample: %s: photo.jpg (part %.0f mm tall, camera at field (%.1f, %.1f, %.1f) mm), truth.yml, "
              "outline.csv (%zu points), calibration/ (%d views)\n",
              dir.c_str(), scene.part_height_mm, c.x, c.y, c.z, scene.top_outline_mm.size(), n);
  return 0;
}
