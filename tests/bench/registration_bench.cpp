// registration_bench: sealpath with registration (issue 11) on synthetic photos through known
// cameras, accuracy and speed.
//
// Accuracy: a table of scenes (the 1280 x 960 webcam with its strong barrel distortion and the
// 12 MP camera, each above the field and off to its side, tilted; parts 40 to 220 mm tall of several
// kinds; one mat turned on the table). For each: the marker fit's RMS, the Hausdorff distance of the
// path (the lattice times the step, as the robot moves) from the true top outline in field mm, and,
// with the mat's place on a machine (a rotation of 0.5 to 2 degrees and a translation, fitted with
// fit_field_to_machine from the exact marker centres), of the machine-lattice path from the true
// outline in machine mm. Once with the TRUE camera model, once with a model calibrated from rendered
// chessboard views (registration::calibrate_camera on JPEGs), so the calibration's error is in the
// chain. Target: every scene within 1.3 mm.
//
// Speed: a 4000 x 3000 registered photo written as JPEG; a = cv::imread + one cv::Canny, b = the
// whole registered sealpath as the sealpath program runs it (load, markers, pose, view, isolation,
// outline, lattice, codes; no overlay), run alternately, the median of each. Target: b / a <= 1.3.
//
// Usage: registration_bench [--accuracy] [--speed] [--no-calibrated] [--only TEXT] [--runs N]
//        (no part named: both). Exit 1 if a scene fails to run, 3 if a scene is over the accuracy bar
//        (the speed is printed, not enforced: it depends on what else the machine runs).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>
#include <unistd.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "autoseal/registration/calibration.h"
#include "autoseal/registration/field_mat.h"
#include "autoseal/registration/field_mat_drawing.h"
#include "autoseal/registration/machine_placement.h"
#include "autoseal/registration/plane_view.h"
#include "autoseal/registration/registered_overlay.h"
#include "autoseal/registration/table_pose.h"
#include "autoseal/registration/registered_path.h"
#include "autoseal/vision/photo.h"
#include "scene/camera_scene.h"
#include "scene/scene.h"

namespace {

namespace fs = std::filesystem;
namespace reg = autoseal::registration;
namespace scene = autoseal::scene;
using reg::CameraModel;

constexpr double kBarMm = 1.3;
constexpr double kSpeedBar = 1.3;

struct SceneCase {
  const char* name;
  bool mp12;                 // the 12 MP camera, else the webcam
  bool aim;                  // pose_looking_at(camera_mm, aim_mm), else pose_looking_down(camera_mm, tilts)
  cv::Point3d camera_mm;     // table frame
  cv::Point3d aim_mm;
  double tilt_y_deg, tilt_x_deg, yaw_deg;
  scene::PartKind part;
  double height_mm;
  cv::Point2d centre_mm;
  double part_rotation_deg;
  scene::MatPlacement mat;   // the mat on the table
  double machine_rotation_deg;  // the mat's place on the machine
  cv::Point2d machine_offset_mm;
};

std::vector<SceneCase> scene_cases() {
  using K = scene::PartKind;
  return {
      {"webcam above, tilted 5", false, false, {200, -150, 650}, {}, 5, -3, 0, K::kLBracket, 40, {200, -150}, 12, {}, 0.5, {12.0, 340.0}},
      {"webcam above, tilted 12", false, false, {200, -110, 700}, {}, -12, 4, 0, K::kPlateWithEars, 90, {200, -150}, 0, {}, 1.5, {47.3, 361.9}},
      {"webcam above, tilted 8, yaw 90", false, false, {200, -150, 720}, {}, 8, 5, 90, K::kEngineBlock, 220, {195, -150}, -4, {}, 2.0, {-30.0, 250.0}},
      {"webcam off-centre 17", false, true, {0, -150, 650}, {200, -150, 0}, 0, 0, 0, K::kChamferedCover, 220, {210, -150}, -5, {}, 1.0, {80.0, 400.0}},
      {"webcam off-centre 20", false, true, {420, -360, 750}, {200, -150, 0}, 0, 0, 0, K::kEngineBlock, 150, {190, -150}, 8, {}, -1.2, {5.0, 310.0}},
      {"webcam off-centre 18, low", false, true, {200, 50, 600}, {200, -150, 0}, 0, 0, 0, K::kRoundedRectangle, 40, {200, -150}, 15, {}, 0.7, {100.0, 500.0}},
      {"webcam, mat turned 4", false, false, {210, -140, 700}, {}, 6, 0, 0, K::kPlateWithEars, 150, {200, -150}, -10, {{15.0, -10.0}, 4.0}, 1.8, {60.0, 330.0}},
      {"12MP above", true, false, {200, -150, 900}, {}, 2, -1, 0, K::kEngineBlock, 180, {195, -150}, -3, {}, 0.6, {20.0, 300.0}},
      {"12MP above, tilted 10", true, false, {200, -150, 850}, {}, 10, 0, 0, K::kRoundedRectangle, 40, {200, -150}, 5, {}, 1.1, {-15.0, 280.0}},
      {"12MP off-centre 20", true, true, {420, -380, 800}, {200, -150, 0}, 0, 0, 0, K::kPlateWithEars, 90, {200, -150}, 20, {}, -0.8, {35.0, 355.0}},
      {"12MP off-centre 15", true, true, {-30, -150, 900}, {200, -150, 0}, 0, 0, 0, K::kLBracket, 220, {205, -150}, -8, {}, 1.6, {70.0, 390.0}},
      {"12MP, mat turned -3", true, false, {200, -160, 880}, {}, -5, 6, 0, K::kChamferedCover, 150, {200, -150}, 0, {{-10.0, 5.0}, -3.0}, 2.0, {44.0, 321.0}},
  };
}

CameraModel camera_of(const SceneCase& c) { return c.mp12 ? scene::camera_12mp() : scene::webcam_1280x960(); }

scene::CameraScene render(const SceneCase& c) {
  scene::CameraSceneOptions o;
  o.camera = camera_of(c);
  o.table_to_camera = c.aim ? scene::pose_looking_at(c.camera_mm, c.aim_mm)
                            : scene::pose_looking_down(c.camera_mm, c.tilt_y_deg, c.tilt_x_deg, c.yaw_deg);
  const double px_per_mm = c.mp12 ? 10.0 : 4.0;
  o.mat = {reg::draw_field_mat(px_per_mm), px_per_mm};
  o.mat_placement = c.mat;
  scene::PrismPart part;
  part.outline_mm = scene::part_outline_mm(c.part, c.centre_mm, c.part_rotation_deg);
  part.height_mm = c.height_mm;
  o.part = part;
  o.noise_sigma = 2.5;
  o.jpeg_quality = 90;
  return scene::render_camera_scene(o);
}

reg::MachinePlacement placement_of(const SceneCase& c) {
  std::vector<reg::TaughtPoint> taught;
  const double a = c.machine_rotation_deg * CV_PI / 180;
  for (int id = 0; id < reg::FieldMat::kMarkerCount; ++id) {
    const cv::Point2d f(reg::FieldMat::kMarkerCentre[static_cast<size_t>(id)][0],
                        reg::FieldMat::kMarkerCentre[static_cast<size_t>(id)][1]);
    taught.push_back({id, f,
                      {std::cos(a) * f.x - std::sin(a) * f.y + c.machine_offset_mm.x,
                       std::sin(a) * f.x + std::cos(a) * f.y + c.machine_offset_mm.y}});
  }
  return reg::fit_field_to_machine(taught);
}

std::vector<cv::Point2d> path_mm(const autoseal::vision::SealpathResult& r) {
  std::vector<cv::Point2d> points;
  for (const autoseal::vision::LatticePoint& q : r.lattice) points.push_back(cv::Point2d(q) * r.step_mm);
  return points;
}

// Calibrates a camera the way a user does: chessboard photos (JPEG) at different places, distances
// and tilts, through `truth`, then registration::calibrate_camera on the files.
CameraModel calibrated(const CameraModel& truth, const fs::path& dir, double* rms_px) {
  fs::create_directories(dir);
  const double sx = truth.image_size.width / 1280.0, sy = truth.image_size.height / 960.0;
  const struct { cv::Point2d at; double distance, tilt_x, tilt_y, roll; } views[] = {
      {{640, 480}, 650, 0, 0, 0},     {{300, 250}, 550, 25, -20, 5},  {{980, 250}, 550, 20, 25, -8},
      {{300, 720}, 550, -25, -20, 3}, {{980, 720}, 550, -20, 25, 10}, {{640, 480}, 500, 35, 0, 0},
      {{640, 480}, 500, 0, 35, 90},   {{450, 480}, 700, -30, 10, -5}, {{830, 480}, 700, 10, -30, 4},
      {{640, 250}, 600, 30, 5, 0},    {{640, 720}, 600, -30, -5, 180}, {{200, 480}, 600, 5, -35, 2},
      {{1080, 480}, 600, -5, 35, -3}, {{640, 480}, 800, 15, 15, 45},
  };
  std::vector<fs::path> files;
  int n = 0;
  for (const auto& v : views) {
    scene::ChessboardOptions board;
    board.seed = static_cast<uint64_t>(100 + n);
    board.noise_sigma = 2.5;
    const cv::Point2d at(v.at.x * sx, v.at.y * sy);
    const scene::ChessboardView view = scene::render_chessboard_view(
        truth, scene::board_pose_in_view(truth, board, at, v.distance, v.tilt_x, v.tilt_y, v.roll), board);
    const fs::path file = dir / ("board_" + std::to_string(++n) + ".jpg");
    cv::imwrite(file.string(), view.image, {cv::IMWRITE_JPEG_QUALITY, 90});
    files.push_back(file);
  }
  const reg::Calibration c = reg::calibrate_camera(files, reg::BoardOptions{});
  *rms_px = c.model.avg_reprojection_error;
  std::printf("calibrated %dx%d from %d of %zu views: RMS %.3f px, fx %.1f (true %.1f), cx %.1f (%.1f), cy %.1f (%.1f)\n",
              truth.image_size.width, truth.image_size.height, c.used_views, files.size(), *rms_px,
              c.model.camera_matrix(0, 0), truth.camera_matrix(0, 0), c.model.camera_matrix(0, 2),
              truth.camera_matrix(0, 2), c.model.camera_matrix(1, 2), truth.camera_matrix(1, 2));
  return c.model;
}

// Where a polyline is farthest from another (closed polylines, field mm): the point of `from`
// sampled every 0.1 mm, and its distance.
std::pair<cv::Point2d, double> farthest(const std::vector<cv::Point2d>& from, const std::vector<cv::Point2d>& to) {
  const auto to_segment = [](cv::Point2d p, cv::Point2d a, cv::Point2d b) {
    const cv::Point2d d = b - a;
    const double t = d.dot(d) > 0 ? std::clamp((p - a).dot(d) / d.dot(d), 0.0, 1.0) : 0.0;
    return cv::norm(p - (a + d * t));
  };
  std::pair<cv::Point2d, double> worst{{}, -1.0};
  for (size_t i = 0; i < from.size(); ++i) {
    const cv::Point2d a = from[i], b = from[(i + 1) % from.size()];
    const int samples = std::max(1, static_cast<int>(std::ceil(cv::norm(b - a) / 0.1)));
    for (int k = 0; k < samples; ++k) {
      const cv::Point2d p = a + (b - a) * (static_cast<double>(k) / samples);
      double best = 1e300;
      for (size_t j = 0; j < to.size(); ++j) best = std::min(best, to_segment(p, to[j], to[(j + 1) % to.size()]));
      if (best > worst.second) worst = {p, best};
    }
  }
  return worst;
}

// The square-on grey view of the plane z = H, at run_registered_sealpath's scale.
cv::Mat top_face_view(const cv::Mat& photo, const CameraModel& camera, const reg::PoseFit& fit, double h, double* mm_per_px) {
  const double native = (fit.camera_mm.z - h) / std::sqrt(camera.camera_matrix(0, 0) * camera.camera_matrix(1, 1)) / 2;
  const double step = reg::FieldMat::kFieldWidth / std::round(reg::FieldMat::kFieldWidth / std::clamp(native, 0.2, 2.0));
  const reg::PlaneView view = reg::view_plane(photo, camera, fit.pose, {0.0, 0.0},
                                              {reg::FieldMat::kFieldWidth, step * std::round(reg::FieldMat::kFieldHeight / step)},
                                              step, h);
  cv::Mat grey;
  cv::cvtColor(view.image, grey, cv::COLOR_BGR2GRAY);
  *mm_per_px = step;
  return grey;
}

// A crop of the top-face view (left), of the face alone (middle) and of the view the edge was
// measured in (right) around `at` (field mm), 8 times enlarged, the true outline in green and the
// found one in red, to see where a scene's error is.
void save_crop(const std::string& file, const cv::Mat& photo, const CameraModel& camera, const reg::RegisteredResult& r,
               double h, const std::vector<cv::Point2d>& truth, cv::Point2d at) {
  double mm_per_px = 0;
  const cv::Mat view = top_face_view(photo, camera, r.fit, h, &mm_per_px);
  const reg::TopFace top = reg::isolate_top_face(view, mm_per_px);
  const int half = static_cast<int>(8.0 / mm_per_px), zoom = 8;
  const cv::Point centre(static_cast<int>(at.x / mm_per_px), static_cast<int>(-at.y / mm_per_px));
  const cv::Rect box = cv::Rect(centre.x - half, centre.y - half, 2 * half, 2 * half) & cv::Rect(0, 0, view.cols, view.rows);
  std::vector<cv::Mat> panels;
  for (const cv::Mat& image : {view, top.face, top.edges}) {
    cv::Mat panel;
    cv::resize(image(box), panel, {}, zoom, zoom, cv::INTER_NEAREST);
    cv::cvtColor(panel, panel, cv::COLOR_GRAY2BGR);
    const auto draw = [&](const std::vector<cv::Point2d>& line, cv::Scalar colour) {
      std::vector<cv::Point> px;
      for (const cv::Point2d& p : line) {
        px.emplace_back(static_cast<int>((p.x / mm_per_px - box.x) * zoom), static_cast<int>((-p.y / mm_per_px - box.y) * zoom));
      }
      cv::polylines(panel, px, true, colour, 1, cv::LINE_AA);
    };
    draw(truth, {0, 200, 0});
    draw(r.field.outline_mm, {0, 0, 255});
    panels.push_back(panel);
  }
  cv::Mat crop;
  cv::hconcat(panels, crop);
  cv::imwrite(file, crop);
  // And the photo there.
  const cv::Point2d px = reg::project_to_photo(camera, r.fit.pose, cv::Point3d(at.x, at.y, h));
  const cv::Rect around = cv::Rect(static_cast<int>(px.x) - 40, static_cast<int>(px.y) - 40, 80, 80) & cv::Rect({}, photo.size());
  cv::Mat photo_crop;
  cv::resize(photo(around), photo_crop, {}, 8, 8, cv::INTER_NEAREST);
  cv::circle(photo_crop, (cv::Point2d(px.x - around.x, px.y - around.y) + cv::Point2d(0.5, 0.5)) * 8, 6, {0, 0, 255}, 1);
  cv::imwrite(file.substr(0, file.size() - 4) + "_photo.png", photo_crop);
}

double median(std::vector<double> v);

struct Row {
  double fit_rms_px = 0, field_mm = 0, outline_mm = 0, machine_mm = 0, view_mm_per_px = 0;
  bool ran = false;
  std::string error;
  std::string where;  // for a scene over the bar: where its outline is farthest from the truth
};

Row measure(const SceneCase& c, const scene::CameraScene& s, const CameraModel& model) {
  Row row;
  try {
    reg::RegisteredOptions options;
    options.part_height_mm = c.height_mm;
    const reg::MachinePlacement placement = placement_of(c);
    const reg::RegisteredResult r = reg::run_registered_sealpath(s.image, model, options, placement);
    row.fit_rms_px = r.fit.rms_px;
    row.view_mm_per_px = r.view_mm_per_px;
    row.field_mm = scene::hausdorff_mm(path_mm(r.field), s.top_outline_mm);
    row.outline_mm = scene::hausdorff_mm(r.field.outline_mm, s.top_outline_mm);
    std::vector<cv::Point2d> truth_machine;
    for (const cv::Point2d& p : s.top_outline_mm) truth_machine.push_back(placement.to_machine(p));
    row.machine_mm = scene::hausdorff_mm(path_mm(r.machine), truth_machine);
    row.ran = true;
    // Where the outline is farthest from the truth: printed for a scene over the bar, drawn for
    // every scene when pictures are asked for.
    const char* pictures = std::getenv("AUTOSEAL_BENCH_IMAGES");
    if (std::max({row.field_mm, row.machine_mm, row.outline_mm}) > kBarMm || pictures) {
      const auto out = farthest(r.field.outline_mm, s.top_outline_mm);
      const auto in = farthest(s.top_outline_mm, r.field.outline_mm);
      char text[200];
      std::snprintf(text, sizeof text,
                    "outline %.2f mm off the truth at field (%.1f, %.1f); the truth %.2f mm from the outline at (%.1f, %.1f)",
                    out.second, out.first.x, out.first.y, in.second, in.first.x, in.first.y);
      if (std::max({row.field_mm, row.machine_mm, row.outline_mm}) > kBarMm) row.where = text;
      if (const char* dir = pictures) {
        std::string name = c.name;
        std::replace(name.begin(), name.end(), ' ', '_');
        std::replace(name.begin(), name.end(), ',', '_');
        save_crop(std::string(dir) + "/" + name + "_worst.png", s.image, model, r, c.height_mm, s.top_outline_mm,
                  in.second > out.second ? in.first : out.first);
      }
    }
    if (const char* dir = std::getenv("AUTOSEAL_BENCH_IMAGES")) {
      // The overlay and the top-face view as isolated, to look at (PNG; spaces in the name -> _).
      std::string name = c.name;
      std::replace(name.begin(), name.end(), ' ', '_');
      std::replace(name.begin(), name.end(), ',', '_');
      cv::imwrite(std::string(dir) + "/" + name + "_overlay.png",
                  reg::render_registered_overlay(s.image, model, r, c.height_mm, c.name));
    }
  } catch (const std::exception& e) {
    row.error = e.what();
    if (row.ran) std::fprintf(stderr, "registration_bench: %s: %s\n", c.name, e.what());
  }
  return row;
}

// Returns false if a scene failed to run.
// 0: every scene ran and is within the bar; 1: a scene failed to run; 3: a scene is over the bar.
int accuracy(bool with_calibrated, const std::string& only, const fs::path& dir) {
  std::vector<SceneCase> cases;
  for (const SceneCase& c : scene_cases()) {
    if (std::string(c.name).find(only) != std::string::npos) cases.push_back(c);
  }
  std::optional<CameraModel> calibrated_webcam, calibrated_12mp;
  double rms_webcam = 0, rms_12mp = 0;
  if (with_calibrated) {
    calibrated_webcam = calibrated(scene::webcam_1280x960(), dir / "cal_webcam", &rms_webcam);
    calibrated_12mp = calibrated(scene::camera_12mp(), dir / "cal_12mp", &rms_12mp);
  }
  std::printf("\n%-32s %-18s %6s %7s | %-29s | %-29s\n", "", "", "", "", "   TRUE camera model", "   CALIBRATED camera model");
  std::printf("%-32s %-18s %6s %7s | %6s %7s %7s %7s | %6s %7s %7s %7s\n", "scene", "part", "H mm", "view", "fit px",
              "outline", "field", "machine", "fit px", "outline", "field", "machine");
  bool all_ran = true;
  double worst[2] = {0, 0};
  const char* worst_name[2] = {"", ""};
  for (const SceneCase& c : cases) {
    const scene::CameraScene s = render(c);
    Row rows[2];
    rows[0] = measure(c, s, camera_of(c));
    if (with_calibrated) rows[1] = measure(c, s, c.mp12 ? *calibrated_12mp : *calibrated_webcam);
    std::printf("%-32s %-18s %6.0f %7.3f |", c.name, scene::to_string(c.part), c.height_mm, rows[0].view_mm_per_px);
    for (int k = 0; k < (with_calibrated ? 2 : 1); ++k) {
      const Row& r = rows[k];
      if (!r.ran) {
        std::printf(" FAILED: %s |", r.error.c_str());
        all_ran = false;
        continue;
      }
      const double w = std::max(r.field_mm, r.machine_mm);
      if (w > worst[k]) {
        worst[k] = w;
        worst_name[k] = c.name;
      }
      std::printf(" %6.3f %7.2f %7.2f %7.2f%s|", r.fit_rms_px, r.outline_mm, r.field_mm, r.machine_mm,
                  w > kBarMm ? " !" : "  ");
    }
    std::printf("\n");
    for (int k = 0; k < 2; ++k) {
      if (!rows[k].where.empty()) std::printf("    %s model: %s\n", k == 0 ? "true" : "calibrated", rows[k].where.c_str());
    }
  }
  std::printf("(view: the top-face view's mm per px; outline: the outline before the lattice, field mm; field, machine:\n"
              " the path on the field's and on the machine's step lattice, Hausdorff from the true top outline, mm)\n");
  const char* kinds[2] = {"true camera model", "calibrated camera model"};
  for (int k = 0; k < (with_calibrated ? 2 : 1); ++k) {
    std::printf("%s: worst %.2f mm (%s); every scene within %.1f mm: %s\n", kinds[k], worst[k], worst_name[k], kBarMm,
                all_ran && worst[k] <= kBarMm ? "yes" : "NO");
  }
  if (with_calibrated) std::printf("calibration RMS: webcam %.3f px, 12 MP %.3f px\n", rms_webcam, rms_12mp);
  if (!all_ran) return 1;
  for (int k = 0; k < (with_calibrated ? 2 : 1); ++k) {
    if (worst[k] > kBarMm) return 3;
  }
  return 0;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : (v[n / 2 - 1] + v[n / 2]) / 2;
}

bool speed(int runs, const fs::path& dir) {
  fs::create_directories(dir);
  const SceneCase c{"12MP speed", true, false, {200, -150, 900}, {}, 4, -2, 0, scene::PartKind::kEngineBlock, 150,
                    {195, -150}, 6, {}, 1.0, {20.0, 300.0}};
  scene::CameraScene s = render(c);
  const std::string path = (dir / "registered_4000x3000.jpg").string();
  cv::imwrite(path, s.image, {cv::IMWRITE_JPEG_QUALITY, 90});
  const CameraModel camera = camera_of(c);
  reg::RegisteredOptions options;
  options.part_height_mm = c.height_mm;
  const reg::MachinePlacement placement = placement_of(c);
  using clock = std::chrono::steady_clock;
  auto ms = [](clock::time_point t0) { return std::chrono::duration<double, std::milli>(clock::now() - t0).count(); };
  std::vector<double> a, b;
  size_t codes = 0;
  for (int i = 0; i < runs + 1; ++i) {  // the first round warms up and is not counted
    clock::time_point t0 = clock::now();
    {
      const cv::Mat grey = cv::imread(path, cv::IMREAD_GRAYSCALE);
      cv::Mat edges;
      cv::Canny(grey, edges, 50, 150);
      if (edges.empty()) return false;
    }
    const double ta = ms(t0);
    t0 = clock::now();
    {
      // As sealpath does it: the photo loaded with its checks, the whole chain to the codes.
      const reg::RegisteredResult r =
          reg::run_registered_sealpath(autoseal::vision::load_colour(path), camera, options, placement);
      codes = r.machine.codes.size();
    }
    const double tb = ms(t0);
    if (i > 0) {
      a.push_back(ta);
      b.push_back(tb);
    }
  }
  // Where b's time goes: the chain's stages one by one, as run_registered_sealpath calls them.
  std::vector<double> t_load, t_markers, t_pose, t_view, t_isolate, t_path;
  for (int i = 0; i < runs; ++i) {
    clock::time_point t0 = clock::now();
    const cv::Mat photo = autoseal::vision::load_colour(path);
    t_load.push_back(ms(t0));
    t0 = clock::now();
    const reg::MatSighting sighting = reg::find_mat_markers(photo);
    t_markers.push_back(ms(t0));
    t0 = clock::now();
    const reg::PoseFit fit = reg::fit_table_pose(camera, photo.size(), sighting);
    t_pose.push_back(ms(t0));
    t0 = clock::now();
    double mm_per_px = 0;
    const cv::Mat grey = top_face_view(photo, camera, fit, c.height_mm, &mm_per_px);
    t_view.push_back(ms(t0));
    t0 = clock::now();
    const cv::Mat isolated = reg::isolate_top_face(grey, mm_per_px).face;
    t_isolate.push_back(ms(t0));
    t0 = clock::now();
    autoseal::vision::SealpathOptions field_options;
    field_options.field = {reg::FieldMat::kFieldWidth, mm_per_px * grey.rows};
    const autoseal::vision::SealpathResult r = autoseal::vision::run_sealpath(isolated, field_options);
    t_path.push_back(ms(t0));
    if (i == 0) std::printf("the top-face view: %d x %d px at %.3f mm/px\n", grey.cols, grey.rows, mm_per_px);
  }
  std::printf("stages (medians, ms): load (colour JPEG) %.1f, markers %.1f, pose %.1f, view (remap + grey) %.1f, "
              "isolation %.1f, outline + lattice + codes %.1f\n",
              median(t_load), median(t_markers), median(t_pose), median(t_view), median(t_isolate), median(t_path));
  const double ma = median(a), mb = median(b);
  std::printf("\n4000x3000 JPEG, %d runs side by side (medians): a = imread+Canny %.1f ms   b = registered sealpath %.1f ms"
              " (%zu codes)   b/a = %.2f   (target <= %.1f: %s)\n",
              runs, ma, mb, codes, mb / ma, kSpeedBar, mb / ma <= kSpeedBar ? "yes" : "NO");
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  bool want_accuracy = false, want_speed = false, with_calibrated = true;
  int runs = 7;
  std::string only;  // scenes whose name holds this
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--accuracy") {
      want_accuracy = true;
    } else if (arg == "--speed") {
      want_speed = true;
    } else if (arg == "--only" && i + 1 < argc) {
      only = argv[++i];
    } else if (arg == "--no-calibrated") {
      with_calibrated = false;
    } else if (arg == "--runs" && i + 1 < argc) {
      runs = std::atoi(argv[++i]);
      if (runs < 1 || runs > 1000) {
        std::fprintf(stderr, "registration_bench: --runs expects 1 to 1000, got %s\n", argv[i]);
        return 2;
      }
    } else {
      std::fprintf(stderr, "usage: registration_bench [--accuracy] [--speed] [--no-calibrated] [--only TEXT] [--runs N]\n");
      return 2;
    }
  }
  if (!want_accuracy && !want_speed) want_accuracy = want_speed = true;
  std::setvbuf(stdout, nullptr, _IOLBF, 0);  // each row as it is measured, also into a file
  const fs::path dir = fs::temp_directory_path() / ("registration_bench_" + std::to_string(::getpid()));
  int status = 0;
  try {
    if (want_accuracy) status = accuracy(with_calibrated, only, dir);
    if (want_speed && !speed(runs, dir) && status == 0) status = 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "registration_bench: %s\n", e.what());
    status = 1;
  }
  std::error_code ec;
  fs::remove_all(dir, ec);
  return status;
}
