// camera.yml: the calibrated camera as an OpenCV FileStorage file, with the keys of OpenCV's own
// calibration sample (camera_matrix, distortion_coefficients, image_width, image_height,
// avg_reprojection_error, and how it was made: calibration_time, nr_of_frames, board_width,
// board_height, square_size, per_view_reprojection_errors, coverage). Written by `sealcal camera`,
// read by sealpath and `sealcal check`.
#ifndef AUTOSEAL_REGISTRATION_CAMERA_FILE_H
#define AUTOSEAL_REGISTRATION_CAMERA_FILE_H

#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "autoseal/registration/camera_model.h"

namespace autoseal::registration {

// How a camera model was obtained; written beside it so the user can judge it later. Every field is
// optional when reading (a camera.yml from another tool may lack them): zero or empty if absent.
struct CalibrationRecord {
  std::string calibration_time;                    // UTC, ISO 8601 (2026-12-18T12:53:02Z)
  int nr_of_frames = 0;                            // the views used
  cv::Size board_inner_corners;                    // board_width x board_height
  double square_size_mm = 0.0;                     // square_size
  std::vector<double> per_view_reprojection_errors;  // RMS per used view, px
  double coverage = 0.0;                           // fraction of the image the views' boards cover
};

struct CameraFile {
  CameraModel model;
  CalibrationRecord record;
};

// Why camera.yml cannot be used. what() names the file, the key (if one is at fault) and what was
// expected there, e.g. "camera.yml: key 'camera_matrix': expected fx > 0, found -500".
class CameraFileError : public std::runtime_error {
 public:
  CameraFileError(std::filesystem::path path, std::string key, const std::string& problem);
  const std::filesystem::path& path() const noexcept { return path_; }
  const std::string& key() const noexcept { return key_; }  // empty when the file as a whole is bad

 private:
  std::filesystem::path path_;
  std::string key_;
};

// Reads and checks camera.yml: the file exists and is a FileStorage (YAML, XML or JSON); each
// required key is present with the right type and shape: camera_matrix a 3 x 3 real matrix
// [fx 0 cx; 0 fy cy; 0 0 1] with fx, fy > 0 and (cx, cy) inside the image; distortion_coefficients
// 1 x N or N x 1 with N in {4, 5, 8, 12, 14}, all finite (returned as 1 x N, CV_64F); image_width,
// image_height positive integers; avg_reprojection_error a finite real >= 0. The record's keys are
// checked the same way when present. Throws CameraFileError.
CameraFile read_camera_file(const std::filesystem::path& path);

// The model alone (what sealpath needs); the same checks.
CameraModel read_camera_model(const std::filesystem::path& path);

// Writes camera.yml atomically (the old file stays until the new one is complete). The text is put
// through read_camera_file's checks first: a file it would refuse is never written (CameraFileError).
// Throws autoseal::OutputFileError when the file cannot be written.
void write_camera_file(const std::filesystem::path& path, const CameraFile& file);

// The FileStorage text write_camera_file writes (YAML).
std::string camera_file_text(const CameraFile& file);

}  // namespace autoseal::registration

#endif  // AUTOSEAL_REGISTRATION_CAMERA_FILE_H
