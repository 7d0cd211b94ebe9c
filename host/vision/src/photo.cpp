#include "autoseal/vision/photo.h"

#include <cstdio>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "autoseal/vision/vision_error.h"

namespace autoseal::vision {

namespace {

[[noreturn]] void unreadable(const std::filesystem::path& path, const std::string& why) {
  throw VisionError(VisionErrorKind::kUnreadableInput, "cannot read " + path.string() + ": " + why);
}

std::vector<uchar> read_bytes(const std::filesystem::path& path) {
  std::error_code ec;
  const auto status = std::filesystem::status(path, ec);
  if (ec || !std::filesystem::exists(status)) {
    unreadable(path, "no such file");
  }
  if (std::filesystem::is_directory(status)) {
    unreadable(path, "it is a directory");
  }
  std::FILE* file = std::fopen(path.c_str(), "rb");
  if (file == nullptr) {
    unreadable(path, "permission denied or not a regular file");
  }
  std::vector<uchar> bytes;
  uchar buffer[1 << 16];
  size_t got = 0;
  while ((got = std::fread(buffer, 1, sizeof buffer, file)) > 0) {
    bytes.insert(bytes.end(), buffer, buffer + got);
  }
  const bool failed = std::ferror(file) != 0;
  std::fclose(file);
  if (failed) {
    unreadable(path, "read error");
  }
  if (bytes.empty()) {
    unreadable(path, "the file is empty (0 bytes)");
  }
  return bytes;
}

// libjpeg decodes a cut JPEG with only a warning and fills the rest with grey; refuse it instead.
bool is_truncated_jpeg(const std::vector<uchar>& bytes) {
  if (bytes.size() < 4 || bytes[0] != 0xFF || bytes[1] != 0xD8) {
    return false;
  }
  // The end-of-image marker must be there; some cameras append a few padding bytes after it.
  const size_t tail = bytes.size() > 4096 ? bytes.size() - 4096 : 0;
  for (size_t i = bytes.size() - 1; i > tail; --i) {
    if (bytes[i - 1] == 0xFF && bytes[i] == 0xD9) {
      return false;
    }
  }
  return true;
}

cv::Mat decode(const std::filesystem::path& path, int flags) {
  const std::vector<uchar> bytes = read_bytes(path);
  if (is_truncated_jpeg(bytes)) {
    unreadable(path, "truncated JPEG (no end-of-image marker)");
  }
  cv::Mat image;
  try {
    image = cv::imdecode(bytes, flags);
  } catch (const cv::Exception& error) {
    unreadable(path, std::string("not an image OpenCV can decode (") + error.err + ")");
  }
  if (image.empty()) {
    unreadable(path, "not an image OpenCV can decode, or truncated");
  }
  if (image.cols < 16 || image.rows < 16) {
    unreadable(path, "image is " + std::to_string(image.cols) + "x" + std::to_string(image.rows) +
                         " px, too small for a photo of a part");
  }
  return image;
}

}  // namespace

cv::Mat to_gray8(const cv::Mat& image) {
  cv::Mat grey;
  switch (image.channels()) {
    case 1:
      grey = image;
      break;
    case 3:
      cv::cvtColor(image, grey, cv::COLOR_BGR2GRAY);
      break;
    case 4:
      cv::cvtColor(image, grey, cv::COLOR_BGRA2GRAY);
      break;
    default:
      throw VisionError(VisionErrorKind::kUnreadableInput,
                        "unsupported channel count " + std::to_string(image.channels()));
  }
  if (grey.depth() == CV_8U) {
    return grey;
  }
  double min_value = 0.0;
  double max_value = 0.0;
  cv::minMaxLoc(grey, &min_value, &max_value);
  cv::Mat out;
  const double scale = max_value > 0.0 ? 255.0 / max_value : 1.0;
  grey.convertTo(out, CV_8U, scale);
  return out;
}

cv::Mat load_grayscale(const std::filesystem::path& path) {
  // IMREAD_GRAYSCALE lets libjpeg skip the colour conversion; IMREAD_ANYDEPTH keeps 16 bit; both
  // leave EXIF orientation on (only IMREAD_IGNORE_ORIENTATION / IMREAD_UNCHANGED turn it off).
  return to_gray8(decode(path, cv::IMREAD_GRAYSCALE | cv::IMREAD_ANYDEPTH));
}

cv::Mat load_colour(const std::filesystem::path& path) {
  cv::Mat image = decode(path, cv::IMREAD_COLOR | cv::IMREAD_ANYDEPTH);
  if (image.depth() != CV_8U) {
    double min_value = 0.0;
    double max_value = 0.0;
    cv::minMaxLoc(image.reshape(1), &min_value, &max_value);
    cv::Mat out;
    image.convertTo(out, CV_8U, max_value > 0.0 ? 255.0 / max_value : 1.0);
    return out;
  }
  return image;
}

}  // namespace autoseal::vision
