// A webcam-like camera for the registration unit tests that need no renders: 1280 x 960, f = 1000
// px, the principal point off centre, strong barrel distortion (k1 = -0.3).
#ifndef AUTOSEAL_TESTS_REGISTRATION_TEST_CAMERA_H
#define AUTOSEAL_TESTS_REGISTRATION_TEST_CAMERA_H

#include "autoseal/registration/camera_model.h"

namespace autoseal::registration::testing {

inline CameraModel distorted_webcam() {
  CameraModel c;
  c.camera_matrix = cv::Matx33d(1000, 0, 652, 0, 1000, 471, 0, 0, 1);
  c.distortion = (cv::Mat_<double>(1, 5) << -0.3, 0.12, 0.0005, -0.0003, -0.02);
  c.image_size = cv::Size(1280, 960);
  return c;
}

}  // namespace autoseal::registration::testing

#endif  // AUTOSEAL_TESTS_REGISTRATION_TEST_CAMERA_H
