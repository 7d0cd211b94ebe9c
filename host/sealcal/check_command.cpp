// `sealcal check PHOTO --camera camera.yml [-o check.png]`: is the mat seen well enough for a job?
// Finds the mat's markers, fits the table's pose through the camera, prints the camera's height and
// tilt above the table and the fit's RMS (overall and per marker), and draws what it found.
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <opencv2/imgcodecs.hpp>

#include "autoseal/atomic_write.h"
#include "autoseal/registration/camera_file.h"
#include "autoseal/registration/registered_overlay.h"
#include "autoseal/registration/table_pose.h"
#include "autoseal/vision/photo.h"
#include "autoseal/vision/vision_error.h"
#include "commands.h"

namespace autoseal::sealcal {

namespace {

namespace fs = std::filesystem;
namespace reg = registration;

constexpr const char* kHelp =
    "Take the photo as a job photo: the camera where it will be, the whole mat with its four markers in view.\n"
    "Exit codes:\n"
    "  0  ok: the markers fit one flat mat within 1 px RMS (a job photo like this registers)\n"
    "  2  usage error\n"
    "  3  the photo cannot be read\n"
    "  7  cannot write the check PNG\n"
    "  8  registration failed: fewer than 3 markers found, a fit over 1 px RMS, or a photo whose size is not\n"
    "     the calibration's (the PNG, if asked, is still written to show what was found)\n"
    "  9  camera.yml missing or corrupt";

struct CheckArguments {
  std::string photo;
  std::string camera;
  std::string output;
};

int fail(int code, const std::string& message) {
  std::fprintf(stderr, "sealcal check: %s\n", message.c_str());
  return code;
}

int write_png(const std::string& path, const cv::Mat& image) {
  std::vector<uchar> png;
  if (!cv::imencode(".png", image, png)) return fail(kInternal, "cannot encode the PNG");
  try {
    write_file_atomically(path, std::string_view(reinterpret_cast<const char*>(png.data()), png.size()));
  } catch (const OutputFileError& e) {
    return fail(kCannotWrite, e.what());
  }
  std::printf("wrote %s\n", path.c_str());
  return kOk;
}

int run_check(const CheckArguments& args) {
  reg::CameraModel camera;
  try {
    camera = reg::read_camera_model(args.camera);
  } catch (const reg::CameraFileError& e) {
    return fail(kBadCalibrationFile, e.what());
  }
  cv::Mat photo;
  try {
    photo = vision::load_colour(args.photo);
  } catch (const vision::VisionError& e) {
    return fail(kUnreadableInput, e.what());
  }
  const reg::MatSighting sighting = reg::find_mat_markers(photo);
  std::printf("%s: %zu of 4 markers found", args.photo.c_str(), sighting.markers.size());
  for (size_t i = 0; i < sighting.missing_ids.size(); ++i) {
    std::printf("%s%d", i == 0 ? "; missing id " : ", ", sighting.missing_ids[i]);
  }
  std::printf("\n");
  reg::PoseFit fit;
  try {
    // The fit without its RMS limit, so a poor one is shown and reported; the limit is judged below.
    fit = reg::fit_table_pose(camera, photo.size(), sighting, 1e9);
  } catch (const reg::RegistrationError& e) {
    return fail(kRegistrationFailed, e.what());
  }
  for (size_t m = 0; m < sighting.markers.size(); ++m) {
    std::printf("  marker %d: %.3f px RMS\n", sighting.markers[m].id, fit.marker_rms_px[m]);
  }
  std::printf("marker fit: %.3f px RMS over %d markers (a job needs at most %.1f px)\n", fit.rms_px, fit.markers_used,
              reg::kMaxMarkerFitRmsPx);
  std::printf("camera: %.1f mm above the table at field (%.1f, %.1f) mm, optical axis tilted %.1f deg from vertical\n",
              fit.camera_mm.z, fit.camera_mm.x, fit.camera_mm.y, fit.tilt_deg);
  if (!args.output.empty()) {
    const int written = write_png(args.output, reg::render_mat_check(photo, camera, sighting, fit,
                                                                     fs::path(args.photo).filename().string()));
    if (written != kOk) return written;
  }
  if (fit.rms_px > reg::kMaxMarkerFitRmsPx) {
    return fail(kRegistrationFailed, "the markers do not fit one flat mat within 1 px: the camera moved during the shot, "
                                     "the mat is not flat, or camera.yml is not this camera's");
  }
  return kOk;
}

}  // namespace

void add_check_command(CLI::App& app, Command& run) {
  auto args = std::make_shared<CheckArguments>();
  CLI::App* command = app.add_subcommand("check", "find the mat's markers in a photo: the camera's height, tilt, fit");
  command->footer(kHelp);
  command->add_option("photo", args->photo, "a photo of the mat on the table")->required();
  command->add_option("--camera", args->camera, "camera.yml (sealcal camera)")->required();
  command->add_option("-o,--output", args->output, "also draw what was found into this PNG");
  command->callback([args, &run] { run = [args] { return run_check(*args); }; });
}

}  // namespace autoseal::sealcal
