// The table's pose from the mat's marker corners, and the rays back from the photo to the field
// at a height: corners projected through a known camera (webcam-like, strong barrel distortion)
// stand in for a sighting; the renders of whole photos are tested with the marker finder.
#include "autoseal/registration/table_pose.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include <opencv2/calib3d.hpp>

#include "autoseal/registration/field_mat.h"
#include "test_camera.h"

namespace autoseal::registration {
namespace {

CameraModel webcam() { return testing::distorted_webcam(); }

// A camera `height` mm above field point (cx, cy), looking down, tilted by `tilt_deg` about the
// field's X axis, and turned by `yaw_deg` about the vertical.
TablePose looking_down(double cx, double cy, double height, double tilt_deg, double yaw_deg) {
  const double t = tilt_deg * CV_PI / 180, y = yaw_deg * CV_PI / 180;
  // Camera axes in the field frame: x right, y down the photo (toward -Y), z into the scene (down).
  const cv::Matx33d down(1, 0, 0, 0, -1, 0, 0, 0, -1);
  const cv::Matx33d tilt(1, 0, 0, 0, std::cos(t), -std::sin(t), 0, std::sin(t), std::cos(t));
  const cv::Matx33d yaw(std::cos(y), -std::sin(y), 0, std::sin(y), std::cos(y), 0, 0, 0, 1);
  const cv::Matx33d camera_to_field = yaw * tilt * down;
  const cv::Matx33d r = camera_to_field.t();
  TablePose pose;
  cv::Rodrigues(r, pose.rvec);
  pose.tvec = -(r * cv::Vec3d(cx, cy, height));
  return pose;
}

MatSighting sighting_of(const CameraModel& camera, const TablePose& pose, double noise_px, unsigned seed,
                        std::vector<int> ids = {0, 1, 2, 3}) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, noise_px);
  MatSighting s;
  for (int id = 0; id < FieldMat::kMarkerCount; ++id) {
    if (std::find(ids.begin(), ids.end(), id) == ids.end()) {
      s.missing_ids.push_back(id);
      continue;
    }
    const std::array<cv::Point3d, 4> corners = marker_corners(id);
    const auto px = project_to_photo(camera, pose, std::vector<cv::Point3d>(corners.begin(), corners.end()));
    MarkerSighting m;
    m.id = id;
    for (size_t k = 0; k < 4; ++k) m.corners_px[k] = px[k] + cv::Point2d(noise(rng), noise(rng));
    s.markers.push_back(m);
  }
  return s;
}

TEST(MarkerCorners, FollowOpenCvsOrderFromTheTopLeftClockwiseSeenFromAbove) {
  const auto c = marker_corners(0);
  EXPECT_EQ(c[0], cv::Point3d(-43, 43, 0));
  EXPECT_EQ(c[1], cv::Point3d(-7, 43, 0));
  EXPECT_EQ(c[2], cv::Point3d(-7, 7, 0));
  EXPECT_EQ(c[3], cv::Point3d(-43, 7, 0));
  EXPECT_EQ(marker_corners(2)[0], cv::Point3d(407, -307, 0));
}

TEST(TablePose, RecoversTheCamerasHeightTiltAndPlaceFromFourMarkers) {
  const CameraModel camera = webcam();
  const TablePose truth = looking_down(180, -140, 700, 8, 3);
  const PoseFit fit = fit_table_pose(camera, camera.image_size, sighting_of(camera, truth, 0.1, 1));
  EXPECT_NEAR(fit.camera_mm.x, 180, 2.0);
  EXPECT_NEAR(fit.camera_mm.y, -140, 2.0);
  EXPECT_NEAR(fit.camera_mm.z, 700, 2.0);
  EXPECT_NEAR(fit.tilt_deg, 8, 0.1);
  EXPECT_LT(fit.rms_px, 0.2);
  EXPECT_EQ(fit.markers_used, 4);
  ASSERT_EQ(fit.marker_rms_px.size(), 4u);
}

TEST(TablePose, ThreeMarkersAreEnoughAndTwoAreRefusedNamingTheMissingIds) {
  const CameraModel camera = webcam();
  const TablePose truth = looking_down(200, -150, 650, 4, -2);
  const PoseFit fit = fit_table_pose(camera, camera.image_size, sighting_of(camera, truth, 0.1, 2, {0, 1, 3}));
  EXPECT_NEAR(fit.camera_mm.z, 650, 3.0);
  EXPECT_EQ(fit.markers_used, 3);
  try {
    fit_table_pose(camera, camera.image_size, sighting_of(camera, truth, 0.1, 2, {1, 3}));
    FAIL() << "two markers accepted";
  } catch (const RegistrationError& e) {
    EXPECT_EQ(e.kind(), RegistrationErrorKind::kMarkersMissing);
    EXPECT_NE(std::string(e.what()).find("missing ids 0, 2"), std::string::npos) << e.what();
  }
}

TEST(TablePose, APhotoOfAnotherSizeIsRefused) {
  const CameraModel camera = webcam();
  const TablePose truth = looking_down(200, -150, 700, 0, 0);
  try {
    fit_table_pose(camera, cv::Size(1280, 720), sighting_of(camera, truth, 0.0, 3));
    FAIL() << "accepted";
  } catch (const RegistrationError& e) {
    EXPECT_EQ(e.kind(), RegistrationErrorKind::kSizeMismatch);
    EXPECT_NE(std::string(e.what()).find("1280 x 720"), std::string::npos) << e.what();
  }
}

TEST(TablePose, AMarkerOffItsPlaceOnTheMatFailsTheFit) {
  const CameraModel camera = webcam();
  const TablePose truth = looking_down(200, -150, 700, 5, 0);
  MatSighting s = sighting_of(camera, truth, 0.1, 4);
  // Marker 2 seen 6 px from where a flat mat would put it (a lifted corner of the mat).
  for (cv::Point2d& p : s.markers[2].corners_px) p += cv::Point2d(6, 0);
  try {
    fit_table_pose(camera, camera.image_size, s);
    FAIL() << "accepted";
  } catch (const RegistrationError& e) {
    EXPECT_EQ(e.kind(), RegistrationErrorKind::kBadPoseFit);
    EXPECT_NE(std::string(e.what()).find("not flat"), std::string::npos) << e.what();
  }
}

TEST(BackProject, APointAtTheTopFacesHeightComesBackWhereItWas) {
  const CameraModel camera = webcam();
  const TablePose truth = looking_down(150, -120, 700, 10, 5);
  const PoseFit fit = fit_table_pose(camera, camera.image_size, sighting_of(camera, truth, 0.0, 5));
  for (const double h : {0.0, 40.0, 150.0, 220.0}) {
    const std::vector<cv::Point3d> points = {{20, -20, h}, {380, -30, h}, {200, -150, h}, {30, -280, h}, {390, -290, h}};
    const auto px = project_to_photo(camera, fit.pose, points);
    const auto back = back_project(camera, fit, px, h);
    for (size_t i = 0; i < points.size(); ++i) {
      EXPECT_NEAR(back[i].x, points[i].x, 0.01) << "h " << h << " point " << i;
      EXPECT_NEAR(back[i].y, points[i].y, 0.01) << "h " << h << " point " << i;
    }
  }
}

TEST(BackProject, TheHeightMattersByTensOfMillimetresAtTheFieldsEdge) {
  // The measurement: camera 700 mm up, a 150 mm tall part's top, 150 mm off the axis.
  const CameraModel camera = webcam();
  const TablePose truth = looking_down(200, -150, 700, 0, 0);
  const PoseFit fit = fit_table_pose(camera, camera.image_size, sighting_of(camera, truth, 0.0, 6));
  const auto px = project_to_photo(camera, fit.pose, std::vector<cv::Point3d>{{350, -150, 150}});
  const auto on_table = back_project(camera, fit, px, 0.0);
  EXPECT_NEAR(on_table[0].x - 200, 150 * 700.0 / 550.0, 0.5) << "27 % too far out";
  EXPECT_GT(on_table[0].x - 350, 40.0);
}

TEST(BackProject, AHeightBelowTheTableOrAtTheCameraIsRefused) {
  const CameraModel camera = webcam();
  const PoseFit fit = fit_table_pose(camera, camera.image_size, sighting_of(camera, looking_down(200, -150, 700, 0, 0), 0.0, 7));
  const std::vector<cv::Point2d> px = {{640, 480}};
  for (const double h : {-1.0, 700.5, 5000.0, std::nan("")}) {
    try {
      back_project(camera, fit, px, h);
      FAIL() << h << " accepted";
    } catch (const RegistrationError& e) {
      EXPECT_EQ(e.kind(), RegistrationErrorKind::kBadHeight);
    }
  }
}

}  // namespace
}  // namespace autoseal::registration
