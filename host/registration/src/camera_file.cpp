#include "autoseal/registration/camera_file.h"

#include <cmath>
#include <sstream>
#include <system_error>

#include <opencv2/core/persistence.hpp>

#include "autoseal/atomic_write.h"

namespace autoseal::registration {

namespace fs = std::filesystem;

namespace {

constexpr const char* kCameraMatrix = "camera_matrix";
constexpr const char* kDistortion = "distortion_coefficients";
constexpr const char* kImageWidth = "image_width";
constexpr const char* kImageHeight = "image_height";
constexpr const char* kAvgError = "avg_reprojection_error";
constexpr const char* kTime = "calibration_time";
constexpr const char* kFrames = "nr_of_frames";
constexpr const char* kBoardWidth = "board_width";
constexpr const char* kBoardHeight = "board_height";
constexpr const char* kSquareSize = "square_size";
constexpr const char* kPerView = "per_view_reprojection_errors";
constexpr const char* kCoverage = "coverage";

std::string message_for(const fs::path& path, const std::string& key, const std::string& problem) {
  std::string text = path.string() + ": ";
  if (!key.empty()) text += "key '" + key + "': ";
  return text + problem;
}

std::string number(double value) {
  std::ostringstream out;
  out.precision(10);
  out << value;
  return out.str();
}

bool valid_distortion_count(int n) { return n == 4 || n == 5 || n == 8 || n == 12 || n == 14; }

// The checks read_camera_file makes on a model, also made before writing one.
void check_model(const fs::path& path, const CameraModel& m) {
  if (m.image_size.width <= 0) {
    throw CameraFileError(path, kImageWidth, "expected a positive integer, found " + std::to_string(m.image_size.width));
  }
  if (m.image_size.height <= 0) {
    throw CameraFileError(path, kImageHeight, "expected a positive integer, found " + std::to_string(m.image_size.height));
  }
  const cv::Matx33d& k = m.camera_matrix;
  for (int i = 0; i < 9; ++i) {
    if (!std::isfinite(k.val[i])) throw CameraFileError(path, kCameraMatrix, "expected finite numbers, found " + number(k.val[i]));
  }
  if (!(k(0, 0) > 0)) throw CameraFileError(path, kCameraMatrix, "expected fx (row 0, column 0) > 0, found " + number(k(0, 0)));
  if (!(k(1, 1) > 0)) throw CameraFileError(path, kCameraMatrix, "expected fy (row 1, column 1) > 0, found " + number(k(1, 1)));
  if (k(1, 0) != 0 || k(2, 0) != 0 || k(2, 1) != 0 || k(2, 2) != 1) {
    throw CameraFileError(path, kCameraMatrix, "expected the form [fx s cx; 0 fy cy; 0 0 1]");
  }
  const double cx = k(0, 2), cy = k(1, 2);
  if (!(cx > 0 && cx < m.image_size.width && cy > 0 && cy < m.image_size.height)) {
    throw CameraFileError(path, kCameraMatrix,
                          "expected the principal point inside the " + std::to_string(m.image_size.width) + " x " +
                              std::to_string(m.image_size.height) + " image, found (" + number(cx) + ", " + number(cy) +
                              ")");
  }
  const cv::Mat& d = m.distortion;
  if (d.empty() || (d.rows != 1 && d.cols != 1) || d.channels() != 1 || !valid_distortion_count(static_cast<int>(d.total()))) {
    throw CameraFileError(path, kDistortion,
                          "expected a 1 x N or N x 1 matrix with N = 4, 5, 8, 12 or 14, found " + std::to_string(d.rows) +
                              " x " + std::to_string(d.cols) + (d.channels() != 1 ? " with several channels" : ""));
  }
  cv::Mat d64;
  d.convertTo(d64, CV_64F);
  for (size_t i = 0; i < d64.total(); ++i) {
    if (!std::isfinite(d64.at<double>(static_cast<int>(i)))) {
      throw CameraFileError(path, kDistortion, "expected finite numbers, found " + number(d64.at<double>(static_cast<int>(i))));
    }
  }
  if (!(std::isfinite(m.avg_reprojection_error) && m.avg_reprojection_error >= 0)) {
    throw CameraFileError(path, kAvgError, "expected a finite number >= 0 (px), found " + number(m.avg_reprojection_error));
  }
}

// A FileStorage node read with the key it came from, so every complaint names it.
class Reader {
 public:
  Reader(const fs::path& path, const cv::FileNode& root) : path_(path), root_(root) {}

  cv::FileNode node(const char* key, bool required) const {
    const cv::FileNode n = root_[key];
    if (n.empty() && required) throw CameraFileError(path_, key, "missing (a required key)");
    return n;
  }

  int integer(const char* key) const {
    const cv::FileNode n = node(key, true);
    if (!n.isInt()) throw CameraFileError(path_, key, "expected an integer, found " + kind_of(n));
    return static_cast<int>(n);
  }

  double real(const char* key) const {
    const cv::FileNode n = node(key, true);
    if (!n.isReal() && !n.isInt()) throw CameraFileError(path_, key, "expected a number, found " + kind_of(n));
    const double value = static_cast<double>(n);
    if (!std::isfinite(value)) throw CameraFileError(path_, key, "expected a finite number, found " + number(value));
    return value;
  }

  std::string text(const char* key) const {
    const cv::FileNode n = node(key, true);
    if (!n.isString()) throw CameraFileError(path_, key, "expected a string, found " + kind_of(n));
    return static_cast<std::string>(n);
  }

  // An opencv-matrix of reals (any depth), as CV_64F.
  cv::Mat matrix(const char* key) const {
    const cv::FileNode n = node(key, true);
    cv::Mat m;
    if (n.isMap() && !n["rows"].empty() && !n["cols"].empty() && !n["dt"].empty() && !n["data"].empty()) {
      const cv::FileNode rows = n["rows"], cols = n["cols"], data = n["data"];
      if (rows.isInt() && cols.isInt() && data.isSeq() && n["dt"].isString() &&
          static_cast<std::string>(n["dt"]).size() == 1 &&
          static_cast<size_t>(static_cast<int>(rows)) * static_cast<size_t>(static_cast<int>(cols)) != data.size()) {
        throw CameraFileError(path_, key,
                              "expected rows x cols numbers in data, found " + std::to_string(static_cast<int>(rows)) +
                                  " x " + std::to_string(static_cast<int>(cols)) + " with " + std::to_string(data.size()) +
                                  " numbers");
      }
      try {
        n >> m;
      } catch (const cv::Exception& e) {
        throw CameraFileError(path_, key, "expected an opencv-matrix (rows, cols, dt, data): " + e.err);
      }
    }
    if (m.empty()) {
      throw CameraFileError(path_, key, "expected an opencv-matrix (rows, cols, dt, data), found " + kind_of(n));
    }
    if (m.channels() != 1) throw CameraFileError(path_, key, "expected a one-channel matrix");
    cv::Mat m64;
    m.convertTo(m64, CV_64F);
    return m64;
  }

 private:
  static std::string kind_of(const cv::FileNode& n) {
    if (n.isInt()) return "an integer";
    if (n.isReal()) return "a real number";
    if (n.isString()) return "the string '" + static_cast<std::string>(n) + "'";
    if (n.isMap()) return "a map";
    if (n.isSeq()) return "a sequence";
    return "nothing";
  }

  fs::path path_;
  cv::FileNode root_;
};

CameraModel read_model(const Reader& r, const fs::path& path) {
  CameraModel m;
  const cv::Mat k = r.matrix(kCameraMatrix);
  if (k.rows != 3 || k.cols != 3) {
    throw CameraFileError(path, kCameraMatrix,
                          "expected a 3 x 3 matrix, found " + std::to_string(k.rows) + " x " + std::to_string(k.cols));
  }
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) m.camera_matrix(i, j) = k.at<double>(i, j);
  }
  const cv::Mat d = r.matrix(kDistortion);
  // A vector becomes 1 x N; any other shape is kept for check_model's complaint.
  m.distortion = (d.rows == 1 || d.cols == 1) ? d.reshape(1, 1).clone() : d.clone();
  m.image_size.width = r.integer(kImageWidth);
  m.image_size.height = r.integer(kImageHeight);
  m.avg_reprojection_error = r.real(kAvgError);
  check_model(path, m);
  return m;
}

CalibrationRecord read_record(const Reader& r, const fs::path& path) {
  CalibrationRecord c;
  if (!r.node(kTime, false).empty()) c.calibration_time = r.text(kTime);
  if (!r.node(kFrames, false).empty()) {
    c.nr_of_frames = r.integer(kFrames);
    if (c.nr_of_frames < 1) throw CameraFileError(path, kFrames, "expected a positive integer, found " + std::to_string(c.nr_of_frames));
  }
  if (!r.node(kBoardWidth, false).empty()) {
    c.board_inner_corners.width = r.integer(kBoardWidth);
    if (c.board_inner_corners.width < 2) throw CameraFileError(path, kBoardWidth, "expected an integer >= 2 (inner corners)");
  }
  if (!r.node(kBoardHeight, false).empty()) {
    c.board_inner_corners.height = r.integer(kBoardHeight);
    if (c.board_inner_corners.height < 2) throw CameraFileError(path, kBoardHeight, "expected an integer >= 2 (inner corners)");
  }
  if (!r.node(kSquareSize, false).empty()) {
    c.square_size_mm = r.real(kSquareSize);
    if (!(c.square_size_mm > 0)) throw CameraFileError(path, kSquareSize, "expected a size > 0 (mm), found " + number(c.square_size_mm));
  }
  if (!r.node(kPerView, false).empty()) {
    const cv::Mat e = r.matrix(kPerView);
    if (e.rows != 1 && e.cols != 1) throw CameraFileError(path, kPerView, "expected a 1 x N or N x 1 matrix");
    for (int i = 0; i < static_cast<int>(e.total()); ++i) {
      const double v = e.reshape(1, 1).at<double>(i);
      if (!(std::isfinite(v) && v >= 0)) throw CameraFileError(path, kPerView, "expected errors >= 0 (px), found " + number(v));
      c.per_view_reprojection_errors.push_back(v);
    }
    if (c.nr_of_frames != 0 && static_cast<int>(c.per_view_reprojection_errors.size()) != c.nr_of_frames) {
      throw CameraFileError(path, kPerView,
                            "expected one error per frame (" + std::to_string(c.nr_of_frames) + "), found " +
                                std::to_string(c.per_view_reprojection_errors.size()));
    }
  }
  if (!r.node(kCoverage, false).empty()) {
    c.coverage = r.real(kCoverage);
    if (!(c.coverage >= 0 && c.coverage <= 1)) throw CameraFileError(path, kCoverage, "expected a fraction in [0, 1], found " + number(c.coverage));
  }
  return c;
}

}  // namespace

CameraFileError::CameraFileError(fs::path path, std::string key, const std::string& problem)
    : std::runtime_error(message_for(path, key, problem)), path_(std::move(path)), key_(std::move(key)) {}

CameraFile read_camera_file(const fs::path& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw CameraFileError(path, "", "no such file");
  if (fs::is_directory(path, ec)) throw CameraFileError(path, "", "is a directory, expected a camera.yml file");
  if (fs::file_size(path, ec) == 0) throw CameraFileError(path, "", "is empty, expected an OpenCV FileStorage file (camera.yml)");
  cv::FileStorage storage;
  try {
    if (!storage.open(path.string(), cv::FileStorage::READ)) {
      throw CameraFileError(path, "", "cannot be opened as an OpenCV FileStorage file (camera.yml)");
    }
  } catch (const cv::Exception& e) {
    throw CameraFileError(path, "", "not an OpenCV FileStorage file (YAML, XML or JSON): " + e.err);
  }
  const cv::FileNode root = storage.root();
  if (!root.isMap()) {
    throw CameraFileError(path, "", "not an OpenCV FileStorage file of keys (expected camera_matrix, distortion_coefficients, ...)");
  }
  const Reader reader(path, root);
  CameraFile file;
  file.model = read_model(reader, path);
  file.record = read_record(reader, path);
  return file;
}

CameraModel read_camera_model(const fs::path& path) { return read_camera_file(path).model; }

std::string camera_file_text(const CameraFile& file) {
  cv::FileStorage storage("camera.yml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY | cv::FileStorage::FORMAT_YAML);
  const CalibrationRecord& c = file.record;
  if (!c.calibration_time.empty()) storage << kTime << c.calibration_time;
  if (c.nr_of_frames > 0) storage << kFrames << c.nr_of_frames;
  storage << kImageWidth << file.model.image_size.width;
  storage << kImageHeight << file.model.image_size.height;
  if (c.board_inner_corners.width > 0) storage << kBoardWidth << c.board_inner_corners.width;
  if (c.board_inner_corners.height > 0) storage << kBoardHeight << c.board_inner_corners.height;
  if (c.square_size_mm > 0) storage << kSquareSize << c.square_size_mm;
  storage << kCameraMatrix << cv::Mat(file.model.camera_matrix);
  cv::Mat d;
  file.model.distortion.convertTo(d, CV_64F);
  storage << kDistortion << d.reshape(1, 1);
  storage << kAvgError << file.model.avg_reprojection_error;
  if (!c.per_view_reprojection_errors.empty()) {
    storage << kPerView << cv::Mat(c.per_view_reprojection_errors).reshape(1, 1);
  }
  if (c.coverage > 0) storage << kCoverage << c.coverage;
  return storage.releaseAndGetString();
}

void write_camera_file(const fs::path& path, const CameraFile& file) {
  check_model(path, file.model);
  const std::string text = camera_file_text(file);
  // What is written must read back: the text goes through the reader's checks first.
  cv::FileStorage storage(text, cv::FileStorage::READ | cv::FileStorage::MEMORY);
  const Reader reader(path, storage.root());
  read_model(reader, path);
  read_record(reader, path);
  write_file_atomically(path, text);
}

}  // namespace autoseal::registration
