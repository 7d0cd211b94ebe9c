// Stage 1: load any image OpenCV reads (JPEG, PNG, BMP, TIFF; grey or colour; 8 or 16 bit), EXIF
// orientation honoured, as an 8-bit grey image.
#ifndef AUTOSEAL_VISION_PHOTO_H
#define AUTOSEAL_VISION_PHOTO_H

#include <filesystem>

#include <opencv2/core.hpp>

namespace autoseal::vision {

// Any depth and channel count -> CV_8UC1. 16-bit and float images are scaled so their maximum maps
// to 255 (a 12-bit sensor in a 16-bit file is not left dim); colour is converted with BT.601 weights.
cv::Mat to_gray8(const cv::Mat& image);

// Reads `path` as a grey image (CV_8UC1). Throws VisionError(kUnreadableInput) naming the file and
// the reason: missing, a directory, empty, not an image, zero-size or truncated (a JPEG without its
// end-of-image marker, which libjpeg would otherwise pad with grey).
cv::Mat load_grayscale(const std::filesystem::path& path);

// Same checks, colour (CV_8UC3), for the overlay.
cv::Mat load_colour(const std::filesystem::path& path);

}  // namespace autoseal::vision

#endif  // AUTOSEAL_VISION_PHOTO_H
