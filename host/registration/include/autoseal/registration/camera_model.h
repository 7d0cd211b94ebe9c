// A calibrated camera: OpenCV's pinhole model with its distortion (camera.yml, written by
// `sealcal camera`, read by sealpath and `sealcal check`).
#ifndef AUTOSEAL_REGISTRATION_CAMERA_MODEL_H
#define AUTOSEAL_REGISTRATION_CAMERA_MODEL_H

#include <opencv2/core.hpp>

namespace autoseal::registration {

struct CameraModel {
  cv::Matx33d camera_matrix = cv::Matx33d::eye();  // fx 0 cx; 0 fy cy; 0 0 1 (pixels)
  cv::Mat distortion;                              // k1 k2 p1 p2 [k3 ...], CV_64F, 1 x N
  cv::Size image_size;                             // the photos it was calibrated from
  double avg_reprojection_error = 0.0;             // RMS over the calibration views, px
};

// Where the table (the field frame's z = 0 plane) is for one photo: the field frame -> camera
// transform (x_cam = R * x_field + t), OpenCV's rvec/tvec convention.
struct TablePose {
  cv::Vec3d rvec;
  cv::Vec3d tvec;
};

}  // namespace autoseal::registration

#endif  // AUTOSEAL_REGISTRATION_CAMERA_MODEL_H
