#include "autoseal/registration/calibration.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>
#include <system_error>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace autoseal::registration {

namespace fs = std::filesystem;

namespace {

std::string size_text(cv::Size s) { return std::to_string(s.width) + " x " + std::to_string(s.height); }

std::string fixed(double value, int digits) {
  std::ostringstream out;
  out.setf(std::ios::fixed);
  out.precision(digits);
  out << value;
  return out.str();
}

void check_readable(const fs::path& file) {
  std::error_code ec;
  if (!fs::exists(file, ec)) {
    throw CalibrationError(CalibrationErrorKind::kUnreadableInput, file.string() + ": no such file");
  }
  if (fs::is_directory(file, ec)) {
    throw CalibrationError(CalibrationErrorKind::kUnreadableInput, file.string() + ": is a directory, expected a photo");
  }
  std::ifstream in(file, std::ios::binary);
  if (!in) throw CalibrationError(CalibrationErrorKind::kUnreadableInput, file.string() + ": cannot be opened for reading");
}

// findChessboardCornersSB: first the normal search, then the exhaustive one (slower, finds boards
// at steeper angles and in poorer light).
bool find_corners_sb(const cv::Mat& grey, cv::Size pattern, std::vector<cv::Point2f>& corners) {
  const int flags = cv::CALIB_CB_NORMALIZE_IMAGE | cv::CALIB_CB_ACCURACY;
  if (cv::findChessboardCornersSB(grey, pattern, corners, flags)) return true;
  corners.clear();
  if (cv::findChessboardCornersSB(grey, pattern, corners, flags | cv::CALIB_CB_EXHAUSTIVE)) return true;
  corners.clear();
  return false;
}

// The smallest distance between neighbouring corners, px.
double smallest_corner_spacing(const std::vector<cv::Point2f>& corners, cv::Size pattern) {
  double spacing = 1e9;
  for (int r = 0; r < pattern.height; ++r) {
    for (int c = 0; c < pattern.width; ++c) {
      const cv::Point2f p = corners[static_cast<size_t>(r * pattern.width + c)];
      if (c + 1 < pattern.width) spacing = std::min(spacing, cv::norm(p - corners[static_cast<size_t>(r * pattern.width + c + 1)]));
      if (r + 1 < pattern.height) spacing = std::min(spacing, cv::norm(p - corners[static_cast<size_t>((r + 1) * pattern.width + c)]));
    }
  }
  return spacing;
}

// The board's inner corners in `grey`. Photos up to kDetectLongSide px are searched as they are;
// larger ones (SB takes half a minute on 12 MP) are searched shrunk by an integer factor, and the
// corners found there refined on the full photo with cornerSubPix (a window of a third of a square).
constexpr int kDetectLongSide = 1600;
bool find_corners(const cv::Mat& grey, cv::Size pattern, std::vector<cv::Point2f>& corners) {
  const int long_side = std::max(grey.cols, grey.rows);
  if (long_side <= kDetectLongSide) return find_corners_sb(grey, pattern, corners);
  const int factor = (long_side + kDetectLongSide - 1) / kDetectLongSide;
  cv::Mat small;
  cv::resize(grey, small, cv::Size(grey.cols / factor, grey.rows / factor), 0, 0, cv::INTER_AREA);
  if (!find_corners_sb(small, pattern, corners)) return false;
  const float f = static_cast<float>(factor);
  for (cv::Point2f& p : corners) p = (p + cv::Point2f(0.5f, 0.5f)) * f - cv::Point2f(0.5f, 0.5f);
  const int half_window = std::clamp(static_cast<int>(smallest_corner_spacing(corners, pattern) / 3), 2, 40);
  cv::cornerSubPix(grey, corners, cv::Size(half_window, half_window), cv::Size(-1, -1),
                   cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 50, 0.001));
  return true;
}

double coverage_of(const std::vector<CalibrationView>& views, cv::Size image_size) {
  const double scale = std::min(1.0, 512.0 / std::max(image_size.width, image_size.height));
  const cv::Size mask_size(std::max(1, static_cast<int>(std::lround(image_size.width * scale))),
                           std::max(1, static_cast<int>(std::lround(image_size.height * scale))));
  cv::Mat mask = cv::Mat::zeros(mask_size, CV_8U);
  for (const CalibrationView& view : views) {
    if (!view.used) continue;
    std::vector<cv::Point2f> hull;
    cv::convexHull(view.corners, hull);
    std::vector<cv::Point> polygon;
    for (const cv::Point2f& p : hull) {
      polygon.emplace_back(static_cast<int>(std::lround(static_cast<double>(p.x) * scale)), static_cast<int>(std::lround(static_cast<double>(p.y) * scale)));
    }
    cv::fillConvexPoly(mask, polygon, cv::Scalar(255));
  }
  return static_cast<double>(cv::countNonZero(mask)) / static_cast<double>(mask.total());
}

}  // namespace

void check_board_options(const BoardOptions& board) {
  using L = CalibrationLimits;
  auto side = [](const char* name, int value) {
    if (value < L::kMinBoardSide || value > L::kMaxBoardSide) {
      throw CalibrationError(CalibrationErrorKind::kBadOption,
                             std::string(name) + " " + std::to_string(value) + " out of range: expected " +
                                 std::to_string(L::kMinBoardSide) + " to " + std::to_string(L::kMaxBoardSide) +
                                 " inner corners");
    }
  };
  side("--cols", board.cols);
  side("--rows", board.rows);
  if (!(board.square_mm >= L::kMinSquareMm && board.square_mm <= L::kMaxSquareMm)) {
    throw CalibrationError(CalibrationErrorKind::kBadOption,
                           "--square " + fixed(board.square_mm, 3) + " out of range: expected 1 to 500 mm");
  }
}

std::vector<cv::Point3f> board_object_points(const BoardOptions& board) {
  std::vector<cv::Point3f> points;
  points.reserve(static_cast<size_t>(board.cols * board.rows));
  for (int r = 0; r < board.rows; ++r) {
    for (int c = 0; c < board.cols; ++c) {
      points.emplace_back(static_cast<float>(c * board.square_mm), static_cast<float>(r * board.square_mm), 0.0f);
    }
  }
  return points;
}

std::vector<CalibrationView> find_board_views(const std::vector<fs::path>& images, const BoardOptions& board) {
  check_board_options(board);
  for (const fs::path& file : images) check_readable(file);  // before the slow part: a typo fails at once
  const cv::Size pattern(board.cols, board.rows);
  std::vector<CalibrationView> views;
  for (const fs::path& file : images) {
    CalibrationView view;
    view.file = file;
    cv::Mat grey;
    try {
      grey = cv::imread(file.string(), cv::IMREAD_GRAYSCALE);
    } catch (const cv::Exception&) {
      grey.release();
    }
    if (grey.empty()) {
      view.dropped_because = "not an image OpenCV can decode";
    } else {
      view.image_size = grey.size();
      if (!find_corners(grey, pattern, view.corners)) {
        view.dropped_because = "no " + size_text(pattern) + " board found (the whole board, its white margin included, must be in the photo)";
      } else {
        view.used = true;
      }
    }
    views.push_back(std::move(view));
  }
  return views;
}

Calibration calibrate_from_views(std::vector<CalibrationView> views, const BoardOptions& board) {
  check_board_options(board);
  Calibration result;
  const CalibrationView* first = nullptr;
  for (const CalibrationView& view : views) {
    if (view.image_size.empty()) continue;
    if (first == nullptr) {
      first = &view;
    } else if (view.image_size != first->image_size) {
      throw CalibrationError(CalibrationErrorKind::kRefused,
                             "photos of different sizes: " + first->file.string() + " is " + size_text(first->image_size) +
                                 ", " + view.file.string() + " is " + size_text(view.image_size) +
                                 " (calibrate from photos taken at the resolution the jobs use, none resized or cropped)");
    }
  }
  const std::vector<cv::Point3f> object = board_object_points(board);
  std::vector<std::vector<cv::Point3f>> object_points;
  std::vector<std::vector<cv::Point2f>> image_points;
  for (const CalibrationView& view : views) {
    if (!view.used) continue;
    object_points.push_back(object);
    image_points.push_back(view.corners);
  }
  result.used_views = static_cast<int>(image_points.size());
  if (result.used_views < CalibrationLimits::kMinViews) {
    throw CalibrationError(CalibrationErrorKind::kRefused,
                           "only " + std::to_string(result.used_views) + " usable view" + (result.used_views == 1 ? "" : "s") +
                               " of " + std::to_string(views.size()) + ": at least " +
                               std::to_string(CalibrationLimits::kMinViews) +
                               " are needed (take more photos of the board, tilted and in every part of the frame)");
  }
  const cv::Size image_size = first->image_size;
  cv::Mat k, d, std_intrinsics, std_extrinsics, per_view;
  std::vector<cv::Mat> rvecs, tvecs;
  const double rms = cv::calibrateCamera(object_points, image_points, image_size, k, d, rvecs, tvecs, std_intrinsics,
                                         std_extrinsics, per_view, 0,
                                         cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 100, 1e-12));
  if (!std::isfinite(rms) || rms > CalibrationLimits::kMaxRmsPx) {
    throw CalibrationError(CalibrationErrorKind::kRefused,
                           "RMS reprojection error " + fixed(rms, 3) + " px is over the limit of " +
                               fixed(CalibrationLimits::kMaxRmsPx, 1) +
                               " px (blurred or wrongly matched views: look for the views with the largest errors, "
                               "retake them sharp, the board flat)");
  }
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) result.model.camera_matrix(i, j) = k.at<double>(i, j);
  }
  d.convertTo(result.model.distortion, CV_64F);
  result.model.distortion = result.model.distortion.reshape(1, 1).clone();
  result.model.image_size = image_size;
  result.model.avg_reprojection_error = rms;
  const double cx = result.model.camera_matrix(0, 2), cy = result.model.camera_matrix(1, 2);
  if (!(result.model.camera_matrix(0, 0) > 0 && result.model.camera_matrix(1, 1) > 0 && cx > 0 && cx < image_size.width &&
        cy > 0 && cy < image_size.height)) {
    throw CalibrationError(CalibrationErrorKind::kRefused,
                           "the calibration is implausible (focal length not positive or principal point outside the "
                           "image): the views are too alike; take them from more angles");
  }
  int used = 0;
  for (CalibrationView& view : views) {
    if (view.used) view.rms_px = per_view.at<double>(used++);
  }
  result.coverage = coverage_of(views, image_size);
  result.views = std::move(views);
  return result;
}

Calibration calibrate_camera(const std::vector<fs::path>& images, const BoardOptions& board) {
  return calibrate_from_views(find_board_views(images, board), board);
}

CameraFile camera_file_for(const Calibration& calibration, const BoardOptions& board, const std::string& calibration_time) {
  CameraFile file;
  file.model = calibration.model;
  file.record.calibration_time = calibration_time;
  file.record.nr_of_frames = calibration.used_views;
  file.record.board_inner_corners = cv::Size(board.cols, board.rows);
  file.record.square_size_mm = board.square_mm;
  for (const CalibrationView& view : calibration.views) {
    if (view.used) file.record.per_view_reprojection_errors.push_back(view.rms_px);
  }
  file.record.coverage = calibration.coverage;
  return file;
}

}  // namespace autoseal::registration
