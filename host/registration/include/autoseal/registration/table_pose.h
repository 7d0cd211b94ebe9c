// Where the table is in one photo: the field mat's ArUco markers found in the photo, the table's
// pose fitted to them through the calibrated camera, and the rays between photo pixels and points
// of the field frame at a height above the table (the part's top face is at z = H).
#ifndef AUTOSEAL_REGISTRATION_TABLE_POSE_H
#define AUTOSEAL_REGISTRATION_TABLE_POSE_H

#include <array>
#include <stdexcept>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "autoseal/registration/camera_model.h"

namespace autoseal::registration {

enum class RegistrationErrorKind {
  kSizeMismatch,    // the photo's size is not the calibration's
  kMarkersMissing,  // fewer than 3 of the mat's 4 markers found
  kBadPoseFit,      // the markers do not fit one flat mat through the camera (RMS over the limit)
  kBadHeight,       // a height that is negative or not below the camera
};

class RegistrationError : public std::runtime_error {
 public:
  RegistrationError(RegistrationErrorKind kind, const std::string& message)
      : std::runtime_error(message), kind_(kind) {}
  RegistrationErrorKind kind() const { return kind_; }

 private:
  RegistrationErrorKind kind_;
};

// One of the mat's markers as found in the photo: its id and its four corners in photo pixels (as
// taken, distorted), in OpenCV's order (marker_corners(id)).
struct MarkerSighting {
  int id = -1;
  std::array<cv::Point2d, 4> corners_px;
};

struct MatSighting {
  std::vector<MarkerSighting> markers;  // by id, ascending; only the mat's ids 0..3, each once
  std::vector<int> missing_ids;         // the mat's ids not found
};

// Finds the mat's markers in a photo (CV_8UC1 or CV_8UC3). A large photo is searched at a reduced
// size and each corner refined on the full photo, in a window small enough to stay on the marker's
// black square and its white margin.
MatSighting find_mat_markers(const cv::Mat& photo);

// The largest RMS of the marker fit a job photo may have (issue 11): worse means the camera moved
// during the shot or the mat is not flat.
constexpr double kMaxMarkerFitRmsPx = 1.0;

struct PoseFit {
  TablePose pose;
  double rms_px = 0.0;                 // RMS reprojection error of all corners used
  std::vector<double> marker_rms_px;   // per marker, in MatSighting::markers' order
  cv::Point3d camera_mm;               // the camera's centre in the field frame (z: height above the table)
  double tilt_deg = 0.0;               // the optical axis against the table's normal
  int markers_used = 0;
};

// Fits the table's pose to the sighted markers (solvePnP SQPNP, then Levenberg-Marquardt). Throws
// RegistrationError: kSizeMismatch if `photo_size` is not the calibration's, kMarkersMissing with
// fewer than 3 markers (naming the missing ids), kBadPoseFit if the fit's RMS exceeds
// `max_rms_px` or the camera would not be above the table.
PoseFit fit_table_pose(const CameraModel& camera, cv::Size photo_size, const MatSighting& sighting,
                       double max_rms_px = kMaxMarkerFitRmsPx);

// A field-frame point -> photo pixel (distortion applied).
cv::Point2d project_to_photo(const CameraModel& camera, const TablePose& pose, const cv::Point3d& field_mm);
std::vector<cv::Point2d> project_to_photo(const CameraModel& camera, const TablePose& pose,
                                          const std::vector<cv::Point3d>& field_mm);

// Photo pixels -> the field-frame points at height z_mm on their rays (distortion removed). Throws
// RegistrationError(kBadHeight) if z_mm is negative or not below the camera.
std::vector<cv::Point2d> back_project(const CameraModel& camera, const PoseFit& fit,
                                      const std::vector<cv::Point2d>& photo_px, double z_mm);

}  // namespace autoseal::registration

#endif  // AUTOSEAL_REGISTRATION_TABLE_POSE_H
