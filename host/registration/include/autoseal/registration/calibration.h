// The camera's intrinsics and distortion from photos of a chessboard (`sealcal camera`): the board's
// inner corners in each photo (findChessboardCornersSB), then cv::calibrateCamera. Views it cannot
// use are dropped with their reason; a calibration it cannot trust is refused.
#ifndef AUTOSEAL_REGISTRATION_CALIBRATION_H
#define AUTOSEAL_REGISTRATION_CALIBRATION_H

#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "autoseal/registration/camera_file.h"
#include "autoseal/registration/camera_model.h"

namespace autoseal::registration {

// The chessboard: inner corners (not squares) across and down, and the square's side.
struct BoardOptions {
  int cols = 9;              // inner corners along the board's long side, 2..50
  int rows = 6;              // inner corners along its short side, 2..50
  double square_mm = 25.0;   // 1..500
};

// What refuses a calibration, and the limits it applies.
struct CalibrationLimits {
  static constexpr int kMinViews = 8;              // usable views
  static constexpr double kMaxRmsPx = 1.0;         // RMS reprojection error over all views
  static constexpr double kLowCoverage = 0.5;      // below this `sealcal camera` gives a hint
  static constexpr int kMinBoardSide = 2, kMaxBoardSide = 50;
  static constexpr double kMinSquareMm = 1.0, kMaxSquareMm = 500.0;
};

enum class CalibrationErrorKind {
  kBadOption,        // a board option out of range
  kUnreadableInput,  // an image file missing, a directory or not readable
  kRefused,          // too few usable views, RMS over the limit, photos of different sizes
};

class CalibrationError : public std::runtime_error {
 public:
  CalibrationError(CalibrationErrorKind kind, const std::string& message) : std::runtime_error(message), kind_(kind) {}
  CalibrationErrorKind kind() const noexcept { return kind_; }

 private:
  CalibrationErrorKind kind_;
};

// One photo: whether the board was found, and after calibration its RMS error.
struct CalibrationView {
  std::filesystem::path file;
  cv::Size image_size;                // (0, 0) if it could not be decoded
  std::vector<cv::Point2f> corners;   // cols x rows, row by row; empty if dropped
  bool used = false;
  std::string dropped_because;        // why not used ("no 9 x 6 board found", "not an image ...")
  double rms_px = 0.0;                // this view's reprojection RMS, once calibrated
};

struct Calibration {
  CameraModel model;
  std::vector<CalibrationView> views;  // every photo given, in order, used or not
  int used_views = 0;
  // The fraction of the image area covered by the union of the used views' board hulls (the convex
  // hull of each view's inner corners, filled in a mask, all views OR-ed): 1 means the boards were
  // seen everywhere in the frame, where the distortion is to be measured.
  double coverage = 0.0;
};

// Throws CalibrationError(kBadOption) naming the option and its range.
void check_board_options(const BoardOptions& board);

// The board's corners in each photo. Files that are missing, directories or unreadable throw
// CalibrationError(kUnreadableInput); a file that is not an image OpenCV decodes, or without the
// whole board in it, is kept as a dropped view with its reason.
std::vector<CalibrationView> find_board_views(const std::vector<std::filesystem::path>& images, const BoardOptions& board);

// Calibrates from the views find_board_views gave (the views are copied into the result, with their
// per-view errors). Refuses (CalibrationError(kRefused), the message says why) photos of different
// sizes (naming two of them), fewer than CalibrationLimits::kMinViews usable views, and an RMS over
// CalibrationLimits::kMaxRmsPx.
Calibration calibrate_from_views(std::vector<CalibrationView> views, const BoardOptions& board);

// Both steps.
Calibration calibrate_camera(const std::vector<std::filesystem::path>& images, const BoardOptions& board);

// The board's inner corners in the board's own frame (z = 0, mm), in findChessboardCornersSB's order.
std::vector<cv::Point3f> board_object_points(const BoardOptions& board);

// camera.yml's content for a calibration (the record stamped with `calibration_time`).
CameraFile camera_file_for(const Calibration& calibration, const BoardOptions& board, const std::string& calibration_time);

}  // namespace autoseal::registration

#endif  // AUTOSEAL_REGISTRATION_CALIBRATION_H
