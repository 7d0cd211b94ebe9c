// `sealcal camera IMG... -o camera.yml [--cols 9 --rows 6 --square 25]`: the camera's intrinsics and
// distortion from photos of the chessboard (`sealcal board`), written to camera.yml.
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <string>
#include <system_error>
#include <vector>

#include <CLI/CLI.hpp>

#include "autoseal/atomic_write.h"
#include "autoseal/registration/calibration.h"
#include "autoseal/registration/camera_file.h"
#include "commands.h"

namespace autoseal::sealcal {

namespace {

namespace fs = std::filesystem;
using registration::CalibrationError;
using registration::CalibrationErrorKind;
using registration::CalibrationLimits;

constexpr const char* kHelp =
    "Photograph the printed chessboard (sealcal board) 10 to 20 times with the camera and the resolution "
    "the jobs use: tilted up to about 45 degrees, near the centre and in every corner and along every edge "
    "of the frame, the whole board and its white margin in each photo, sharp.\n"
    "Exit codes:\n"
    "  0  ok: camera.yml written\n"
    "  2  usage error or an option out of range (--cols, --rows 2..50, --square 1..500 mm)\n"
    "  3  a photo is missing, a directory or not readable\n"
    "  4  calibration refused: fewer than 8 usable views, an RMS over 1 px, photos of different sizes\n"
    "  7  cannot write camera.yml\n"
    "A photo that is not an image, or in which the whole board is not found, is dropped (and named); "
    "on any error nothing is written.";

struct CameraArguments {
  std::vector<std::string> images;
  std::string output;
  registration::BoardOptions board;
};

std::string utc_now() {
  const std::time_t now = std::time(nullptr);
  std::tm utc{};
  gmtime_r(&now, &utc);
  char text[32];
  std::strftime(text, sizeof text, "%Y-%m-%dT%H:%M:%SZ", &utc);
  return text;
}

int fail(int code, const std::string& message) {
  std::fprintf(stderr, "sealcal camera: %s\n", message.c_str());
  return code;
}

void print_views(const std::vector<registration::CalibrationView>& views, bool calibrated) {
  for (const registration::CalibrationView& view : views) {
    if (!view.used) {
      std::printf("  %s: dropped: %s\n", view.file.string().c_str(), view.dropped_because.c_str());
    } else if (calibrated) {
      std::printf("  %s: used, error %.3f px\n", view.file.string().c_str(), view.rms_px);
    } else {
      std::printf("  %s: board found\n", view.file.string().c_str());
    }
  }
}

int run_camera(const CameraArguments& args) {
  try {
    registration::check_board_options(args.board);
  } catch (const CalibrationError& e) {
    return fail(kUsage, e.what());
  }
  const fs::path output(args.output);
  std::error_code ec;
  if (fs::is_directory(output, ec)) return fail(kCannotWrite, "cannot write " + args.output + ": it is a directory");
  if (output.has_parent_path() && !fs::is_directory(output.parent_path(), ec)) {
    return fail(kCannotWrite, "cannot write " + args.output + ": no directory " + output.parent_path().string());
  }
  std::vector<fs::path> images(args.images.begin(), args.images.end());
  std::vector<registration::CalibrationView> views;
  try {
    views = registration::find_board_views(images, args.board);
  } catch (const CalibrationError& e) {
    return fail(e.kind() == CalibrationErrorKind::kUnreadableInput ? kUnreadableInput : kUsage, e.what());
  }
  registration::Calibration calibration;
  try {
    calibration = registration::calibrate_from_views(views, args.board);
  } catch (const CalibrationError& e) {
    std::printf("%zu photos:\n", views.size());
    print_views(views, false);
    std::fflush(stdout);
    return fail(e.kind() == CalibrationErrorKind::kRefused ? kCalibrationRefused : kUsage,
                std::string("refused, nothing written: ") + e.what());
  }
  std::printf("%zu photos, %d used:\n", calibration.views.size(), calibration.used_views);
  print_views(calibration.views, true);
  const registration::CameraModel& m = calibration.model;
  std::printf("RMS reprojection error: %.3f px (limit %.1f px)\n", m.avg_reprojection_error, CalibrationLimits::kMaxRmsPx);
  std::printf("coverage: %.0f %% of the image (the union of the boards' outlines)\n", 100.0 * calibration.coverage);
  std::printf("focal length: fx %.1f px, fy %.1f px; principal point (%.1f, %.1f) px in %d x %d\n", m.camera_matrix(0, 0),
              m.camera_matrix(1, 1), m.camera_matrix(0, 2), m.camera_matrix(1, 2), m.image_size.width, m.image_size.height);
  if (calibration.coverage < CalibrationLimits::kLowCoverage) {
    std::printf(
        "hint: the boards cover little of the image; the distortion is only measured where they were. Add photos "
        "with the board in the corners and along the edges of the frame.\n");
  }
  try {
    registration::write_camera_file(output, registration::camera_file_for(calibration, args.board, utc_now()));
  } catch (const OutputFileError& e) {
    return fail(kCannotWrite, e.what());
  } catch (const registration::CameraFileError& e) {
    return fail(kCalibrationRefused, std::string("refused, nothing written: ") + e.what());
  }
  std::printf("wrote %s\n", args.output.c_str());
  return kOk;
}

}  // namespace

void add_camera_command(CLI::App& app, Command& run) {
  auto args = std::make_shared<CameraArguments>();
  CLI::App* command = app.add_subcommand("camera", "calibrate the camera from chessboard photos -> camera.yml");
  command->footer(kHelp);
  command->add_option("images", args->images, "the chessboard photos")->required();
  command->add_option("-o,--output", args->output, "camera.yml to write")->required();
  command->add_option("--cols", args->board.cols, "inner corners along the board's long side")->capture_default_str();
  command->add_option("--rows", args->board.rows, "inner corners along its short side")->capture_default_str();
  command->add_option("--square", args->board.square_mm, "the squares' side, mm")->capture_default_str();
  command->callback([args, &run] { run = [args] { return run_camera(*args); }; });
}

}  // namespace autoseal::sealcal
