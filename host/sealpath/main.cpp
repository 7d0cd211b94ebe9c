// sealpath: photo of a part -> CODES.txt (direction codes for the sealant robot) and/or the same path
// as G-code for a GRBL dispensing table, with an optional overlay PNG to check the path at a glance
// and a JSON with the path points in mm.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "autoseal/atomic_write.h"
#include "autoseal/codes_file.h"
#include "autoseal/gcode.h"
#include "autoseal/registration/camera_file.h"
#include "autoseal/registration/machine_placement.h"
#include "autoseal/registration/registered_overlay.h"
#include "autoseal/registration/registered_path.h"
#include "autoseal/registration/table_pose.h"
#include "autoseal/vision/overlay.h"
#include "autoseal/vision/photo.h"
#include "autoseal/vision/pipeline.h"
#include "autoseal/vision/vision_error.h"

namespace {

namespace fs = std::filesystem;
using autoseal::vision::VisionError;
using autoseal::vision::VisionErrorKind;

enum ExitCode : int {
  kOk = 0,
  kInternal = 1,
  kUsage = 2,
  kUnreadableInput = 3,
  kNoPart = 4,
  kPartTouchesEdge = 5,
  kAmbiguousParts = 6,
  kCannotWrite = 7,
  kRegistrationFailed = 8,
  kBadCalibrationFile = 9,
};

constexpr const char* kExitCodesHelp =
    "Exit codes:\n"
    "  0  ok: the codes and/or the G-code (and overlay/JSON if asked) were written\n"
    "  1  internal error (a bug: please report it with the photo)\n"
    "  2  usage error or absurd option (--field, --step, --inset, --canny, --feed, --valve-on/off)\n"
    "  3  cannot read the photo: missing, empty, truncated or not an image\n"
    "  4  no part found on the background\n"
    "  5  the part touches or is cut by the frame edge\n"
    "  6  ambiguous: two parts of similar size\n"
    "  7  cannot write an output file\n"
    "  8  registration failed: fewer than 3 of the mat's markers, a marker fit over 1 px RMS, or a photo\n"
    "     whose size is not the calibration's (--camera)\n"
    "  9  camera.yml or machine.yml missing or corrupt (the file and the key are named)\n"
    "On any error nothing is written (no partial output file is left behind).";

int exit_code_for(VisionErrorKind kind) {
  switch (kind) {
    case VisionErrorKind::kBadOption: return kUsage;
    case VisionErrorKind::kUnreadableInput: return kUnreadableInput;
    case VisionErrorKind::kNoPart: return kNoPart;
    case VisionErrorKind::kPartTouchesEdge: return kPartTouchesEdge;
    case VisionErrorKind::kAmbiguousParts: return kAmbiguousParts;
  }
  return kInternal;
}

int fail(int code, const std::string& message) {
  std::fprintf(stderr, "sealpath: %s\n", message.c_str());
  return code;
}

bool parse_pair(const std::string& text, char separator, double& a, double& b) {
  const size_t at = text.find(separator);
  if (at == std::string::npos) return false;
  try {
    size_t used_a = 0;
    size_t used_b = 0;
    a = std::stod(text.substr(0, at), &used_a);
    b = std::stod(text.substr(at + 1), &used_b);
    return used_a == at && used_b == text.size() - at - 1;
  } catch (const std::exception&) {
    return false;
  }
}

namespace reg = autoseal::registration;

// What registration adds to the codes file, the JSON and the summary.
struct Registered {
  reg::CameraModel camera;
  reg::RegisteredResult result;
  double part_height_mm = 0.0;
  double camera_rms_px = 0.0;
};

std::string json_text(const autoseal::vision::SealpathResult& r, const std::string& source,
                      const autoseal::vision::SealpathOptions& options, const Registered* registered) {
  nlohmann::json j;
  j["format"] = "autoseal-path 1";
  j["source"] = source;
  j["method"] = autoseal::vision::to_string(r.method);
  j["field_mm"] = {options.field.width_mm, options.field.height_mm};
  j["image_px"] = {r.image_size.width, r.image_size.height};
  j["mm_per_px"] = r.mm_per_px;
  j["step_mm"] = r.step_mm;
  j["inset_mm"] = r.inset_mm;
  j["canny"] = {{"low", r.canny.low}, {"high", r.canny.high}, {"automatic", !options.canny.has_value()}};
  j["start_px"] = {r.start_px.x, r.start_px.y};
  j["start_mm"] = {r.start_mm.x, r.start_mm.y};
  j["direction"] = std::string(autoseal::to_string(r.direction));
  j["count"] = r.codes.size();
  j["length_mm"] = std::round(r.length_mm * 1000.0) / 1000.0;
  nlohmann::json points = nlohmann::json::array();
  for (const auto& p : r.lattice) points.push_back({p.x * r.step_mm, p.y * r.step_mm});
  j["points_mm"] = std::move(points);  // path points in order; the last code returns to the first
  std::string codes;
  for (const auto code : r.codes) codes += static_cast<char>('0' + autoseal::to_value(code));
  j["codes"] = codes;
  nlohmann::json outline = nlohmann::json::array();
  for (const auto& p : r.outline_mm) outline.push_back({std::round(p.x * 1000) / 1000, std::round(p.y * 1000) / 1000});
  j["outline_mm"] = std::move(outline);
  if (registered != nullptr) {
    const reg::RegisteredResult& g = registered->result;
    j["registration"] = "mat-aruco";
    j["frame"] = g.placement ? "machine" : "field";
    j["part_height_mm"] = registered->part_height_mm;
    j["camera_rms_px"] = registered->camera_rms_px;
    j["fiducial_rms_px"] = g.fit.rms_px;
    j["camera_mm"] = {g.fit.camera_mm.x, g.fit.camera_mm.y, g.fit.camera_mm.z};
    j["camera_tilt_deg"] = g.fit.tilt_deg;
    nlohmann::json markers = nlohmann::json::array();
    for (size_t i = 0; i < g.sighting.markers.size(); ++i) {
      markers.push_back({{"id", g.sighting.markers[i].id}, {"rms_px", g.fit.marker_rms_px[i]}});
    }
    j["markers"] = std::move(markers);
    j["missing_marker_ids"] = g.sighting.missing_ids;
    j["start_mm"] = {g.start_field_mm.x, g.start_field_mm.y};  // the field frame's, as in the codes file
    if (g.placement) {
      j["start_machine_mm"] = {g.machine.start_mm.x, g.machine.start_mm.y};
      nlohmann::json outline_field = nlohmann::json::array();
      for (const auto& p : g.field.outline_mm) outline_field.push_back({std::round(p.x * 1000) / 1000, std::round(p.y * 1000) / 1000});
      j["outline_field_mm"] = std::move(outline_field);
    }
  }
  return j.dump(1) + "\n";
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"sealpath: photo of a part on a dark background -> direction codes for the sealant robot, or G-code"};
  app.footer(kExitCodesHelp);
  std::string photo;
  std::string codes_path;
  std::string overlay_path;
  std::string json_path;
  std::string field_text = "400x300";
  double step_mm = 1.25;
  std::string method_text = "contour";
  std::string canny_text;
  double inset_mm = 0.0;
  std::string direction_text = "cw";
  bool verbose = false;
  app.add_option("PHOTO", photo, "photo of the part (JPEG, PNG, BMP, TIFF; grey or colour; 8 or 16 bit)")->required();
  std::string gcode_path;
  autoseal::GcodeOptions gcode;
  app.add_option("-o,--output", codes_path, "CODES.txt to write (-o, --gcode or both)")->type_name("CODES.txt");
  CLI::Option* gcode_option =
      app.add_option("--gcode", gcode_path, "also or instead write the path as G-code for a GRBL dispensing table")
          ->type_name("FILE.nc");
  app.add_option("--feed", gcode.feed_mm_per_min, "G-code: the bead's feed in mm/min (1 to 20000; needed with --gcode)")
      ->type_name("MM_PER_MIN")
      ->needs(gcode_option);
  app.add_option("--valve-on", gcode.valve_on, "G-code: the valve-on command, an M word with optional S, P (M8, M7, M3 S1000, M106)")
      ->type_name("WORDS")
      ->needs(gcode_option)->capture_default_str();
  app.add_option("--valve-off", gcode.valve_off, "G-code: the valve-off command (M9, M5, M107)")
      ->type_name("WORDS")
      ->needs(gcode_option)->capture_default_str();
  app.add_option("--field", field_text, "WxH: mm of the field the photo covers")->capture_default_str();
  app.add_option("--step", step_mm, "lattice step in mm (1.25 = 90 degrees on a 5 mm lead)")->capture_default_str();
  app.add_option("--method", method_text, "contour (robust, default) or paper (the paper's projections + scan)")
      ->check(CLI::IsMember({"contour", "paper"}))->capture_default_str();
  app.add_option("--overlay", overlay_path, "also write an overlay PNG: photo, outline, path, start, arrows, legend");
  app.add_option("--json", json_path, "also write the metadata and the path points (mm) as JSON");
  app.add_option("--canny", canny_text, "LOW,HIGH Canny thresholds (default: derived from the image)");
  app.add_option("--inset", inset_mm, "mm to run the bead inside the edge")->capture_default_str();
  app.add_option("--direction", direction_text, "cw or ccw (seen from above, Y up)")
      ->check(CLI::IsMember({"cw", "ccw"}))->capture_default_str();
  std::string camera_path;
  std::string machine_path;
  double part_height_mm = 0.0;
  CLI::Option* camera_option = app.add_option(
      "--camera", camera_path,
      "camera.yml (sealcal camera): register the photo on the field mat's markers instead of --field");
  CLI::Option* height_option =
      app.add_option("--part-height", part_height_mm, "mm from the table to the part's top face (needed with --camera)")
          ->needs(camera_option);
  app.add_option("--machine", machine_path, "machine.yml (sealcal teach): the path in machine mm, on the machine's lattice")
      ->needs(camera_option);
  app.add_flag("-v,--verbose", verbose, "print what each stage found");
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "sealpath: %s (see --help)\n", e.what());
    return kUsage;
  }

  if (codes_path.empty() && gcode_path.empty()) {
    return fail(kUsage, "nothing to write: give -o CODES.txt, --gcode FILE.nc or both");
  }
  if (!gcode_path.empty()) {
    if (app.count("--feed") == 0) {
      return fail(kUsage, "--gcode needs --feed MM_PER_MIN, the bead's feed (there is no default bead speed)");
    }
    try {
      autoseal::validate_gcode_options(gcode);
      gcode.valve_on = autoseal::parse_valve_command(gcode.valve_on, "--valve-on");
      gcode.valve_off = autoseal::parse_valve_command(gcode.valve_off, "--valve-off");
    } catch (const autoseal::GcodeOptionError& error) {
      return fail(kUsage, error.what());
    }
  }

  const bool registering = !camera_path.empty();
  if (registering) {
    if (height_option->count() == 0) {
      return fail(kUsage, "--camera needs --part-height MM, the height of the part's top face above the table");
    }
    if (!std::isfinite(part_height_mm) || part_height_mm < 0.0) {
      return fail(kUsage, "--part-height must be a height in mm >= 0 (the top face above the table)");
    }
    if (app.count("--field") != 0) {
      return fail(kUsage, "--field is for a photo without registration; with --camera the field is the mat's");
    }
    if (method_text == "paper") {
      return fail(kUsage, "--method paper is the paper's square-on set-up; with --camera the contour method runs");
    }
  }

  autoseal::vision::SealpathOptions options;
  if (!parse_pair(field_text, 'x', options.field.width_mm, options.field.height_mm)) {
    return fail(kUsage, "--field must look like 400x300 (mm), got '" + field_text + "'");
  }
  options.step_mm = step_mm;
  options.inset_mm = inset_mm;
  options.method = method_text == "paper" ? autoseal::vision::Method::kPaper : autoseal::vision::Method::kContour;
  options.direction = direction_text == "ccw" ? autoseal::PathDirection::kCounterClockwise : autoseal::PathDirection::kClockwise;
  if (!canny_text.empty()) {
    autoseal::vision::CannyThresholds thresholds;
    if (!parse_pair(canny_text, ',', thresholds.low, thresholds.high)) {
      return fail(kUsage, "--canny must look like 40,100, got '" + canny_text + "'");
    }
    options.canny = thresholds;
  }

  const std::vector<std::string> outputs = [&] {
    std::vector<std::string> list;
    if (!codes_path.empty()) list.push_back(codes_path);
    if (!gcode_path.empty()) list.push_back(gcode_path);
    if (!overlay_path.empty()) list.push_back(overlay_path);
    if (!json_path.empty()) list.push_back(json_path);
    return list;
  }();
  for (size_t i = 0; i < outputs.size(); ++i) {
    for (size_t k = i + 1; k < outputs.size(); ++k) {
      if (fs::path(outputs[i]).lexically_normal() == fs::path(outputs[k]).lexically_normal()) {
        return fail(kUsage, "two outputs go to the same file " + outputs[i]);
      }
    }
  }

  try {
    autoseal::vision::validate_options(options);
    const std::string source = fs::path(photo).filename().string();
    std::optional<Registered> registered;
    autoseal::vision::SealpathResult result;
    if (registering) {
      const reg::CameraModel camera = reg::read_camera_model(camera_path);
      std::optional<reg::MachinePlacement> placement;
      if (!machine_path.empty()) placement = reg::read_machine_file(machine_path);
      reg::RegisteredOptions registered_options;
      registered_options.path = options;
      registered_options.part_height_mm = part_height_mm;
      registered = Registered{camera,
                              reg::run_registered_sealpath(autoseal::vision::load_colour(photo), camera, registered_options,
                                                           placement),
                              part_height_mm, camera.avg_reprojection_error};
      result = registered->result.placement ? registered->result.machine : registered->result.field;
      if (verbose) {
        const reg::PoseFit& fit = registered->result.fit;
        std::fprintf(stderr,
                     "sealpath: %s: %d markers, fit %.3f px RMS; camera at (%.1f, %.1f, %.1f) mm, tilted %.2f deg; "
                     "top-face view %.4g mm/px\n",
                     photo.c_str(), fit.markers_used, fit.rms_px, fit.camera_mm.x, fit.camera_mm.y, fit.camera_mm.z,
                     fit.tilt_deg, registered->result.view_mm_per_px);
      }
    } else {
      result = autoseal::vision::run_sealpath(autoseal::vision::load_grayscale(photo), options);
    }
    if (verbose) {
      std::fprintf(stderr,
                   "sealpath: %s%s: %dx%d px, %.4g mm/px; method %s; working scale 1/%d; Canny %.1f,%.1f; "
                   "gaps bridged up to %d px; outline %zu points\n",
                   photo.c_str(), registered ? "'s top-face view" : "", result.image_size.width, result.image_size.height, result.mm_per_px,
                   autoseal::vision::to_string(result.method), result.working_scale, result.canny.low,
                   result.canny.high, result.closing_radius, result.outline_px.size());
    }
    // Everything is rendered in memory first, so a failure leaves no output at all.
    autoseal::CodesFile codes_file = autoseal::vision::codes_file_for(result, source);
    if (registered) {
      const reg::RegisteredResult& g = registered->result;
      // The photo has no single scale; the start's pixel is where the camera sees it at z = H.
      codes_file.mm_per_px.reset();
      codes_file.start_px = autoseal::PointXY{std::round(g.start_photo_px.x * 1000) / 1000, std::round(g.start_photo_px.y * 1000) / 1000};
      codes_file.start_mm = autoseal::PointXY{std::round(g.start_field_mm.x * 1000) / 1000, std::round(g.start_field_mm.y * 1000) / 1000};
      if (g.placement) codes_file.start_machine_mm = autoseal::PointXY{g.machine.start_mm.x, g.machine.start_mm.y};
      codes_file.frame = g.placement ? autoseal::PathFrame::kMachine : autoseal::PathFrame::kField;
      codes_file.registration = "mat-aruco";
      codes_file.part_height_mm = registered->part_height_mm;
      codes_file.camera_rms_px = std::round(registered->camera_rms_px * 1000) / 1000;
      codes_file.fiducial_rms_px = std::round(g.fit.rms_px * 1000) / 1000;
    }
    const std::string codes_text = autoseal::format_codes_file(codes_file);
    // The G-code is made from the codes file's own start, step and codes: the same points.
    const std::string gcode_text =
        gcode_path.empty() ? std::string() : autoseal::format_gcode(autoseal::gcode_job_for(codes_file), gcode);
    std::vector<uchar> png;
    if (!overlay_path.empty()) {
      const cv::Mat overlay =
          registered ? reg::render_registered_overlay(autoseal::vision::load_colour(photo), registered->camera, registered->result,
                                                      part_height_mm, source)
                     : autoseal::vision::render_overlay(autoseal::vision::load_colour(photo), result, source);
      if (!cv::imencode(".png", overlay, png)) return fail(kInternal, "cannot encode the overlay PNG");
    }
    const std::string json =
        json_path.empty() ? std::string() : json_text(result, source, options, registered ? &*registered : nullptr);

    std::vector<std::string> written;
    auto write = [&](const std::string& path, std::string_view content) {
      const fs::path parent = fs::path(path).parent_path();
      std::error_code ec;
      if (!parent.empty() && !fs::exists(parent, ec)) {
        fs::create_directories(parent, ec);
        if (ec) throw autoseal::OutputFileError(path, "cannot create directory " + parent.string() + ": " + ec.message());
      }
      autoseal::write_file_atomically(path, content);
      written.push_back(path);
    };
    try {
      if (!codes_path.empty()) write(codes_path, codes_text);
      if (!gcode_path.empty()) write(gcode_path, gcode_text);
      if (!overlay_path.empty()) write(overlay_path, std::string_view(reinterpret_cast<const char*>(png.data()), png.size()));
      if (!json_path.empty()) write(json_path, json);
    } catch (const autoseal::OutputFileError&) {
      for (const std::string& path : written) {
        std::error_code ec;
        fs::remove(path, ec);
      }
      throw;
    }
    if (registered) {
      const reg::RegisteredResult& g = registered->result;
      std::printf("sealpath: registered on %d markers (fit %.2f px RMS), camera %.0f mm above the table, tilted %.1f deg\n",
                  g.fit.markers_used, g.fit.rms_px, g.fit.camera_mm.z, g.fit.tilt_deg);
      if (g.placement) {
        std::printf("sealpath: %zu codes, %.1f mm path, start (%.2f, %.2f) machine mm, %s%s%s\n", result.codes.size(),
                    result.length_mm, g.machine.start_mm.x, g.machine.start_mm.y,
                    std::string(autoseal::to_string(result.direction)).c_str(), codes_path.empty() ? "" : " -> ",
                    codes_path.c_str());
      }
    }
    if (!registered || !registered->result.placement) {
      std::printf("sealpath: %zu codes, %.1f mm path, start (%.2f, %.2f) mm, %s%s%s\n", result.codes.size(),
                  result.length_mm, result.start_mm.x, result.start_mm.y,
                  std::string(autoseal::to_string(result.direction)).c_str(), codes_path.empty() ? "" : " -> ",
                  codes_path.c_str());
    }
    if (!gcode_path.empty()) {
      std::printf("sealpath: G-code, F%g mm/min, valve %s / %s -> %s\n", gcode.feed_mm_per_min, gcode.valve_on.c_str(),
                  gcode.valve_off.c_str(), gcode_path.c_str());
    }
    if (!overlay_path.empty()) std::printf("sealpath: overlay -> %s\n", overlay_path.c_str());
    if (!json_path.empty()) std::printf("sealpath: path JSON -> %s\n", json_path.c_str());
    return kOk;
  } catch (const VisionError& error) {
    return fail(exit_code_for(error.kind()), error.what());
  } catch (const reg::RegistrationError& error) {
    return fail(error.kind() == reg::RegistrationErrorKind::kBadHeight ? kUsage : kRegistrationFailed, error.what());
  } catch (const reg::CameraFileError& error) {
    return fail(kBadCalibrationFile, error.what());
  } catch (const reg::PlacementError& error) {
    return fail(kBadCalibrationFile, error.what());
  } catch (const autoseal::OutputFileError& error) {
    return fail(kCannotWrite, error.what());
  } catch (const cv::Exception& error) {
    return fail(kInternal, std::string("OpenCV error: ") + error.what());
  } catch (const std::exception& error) {
    return fail(kInternal, std::string("internal error: ") + error.what());
  }
}
