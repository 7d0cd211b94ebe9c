// The square-on view of a plane: small light spots put into a photo where a distorted webcam sees
// known points at the plane's height appear in the view at those points' field positions.
#include "autoseal/registration/plane_view.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "autoseal/registration/table_pose.h"
#include "test_camera.h"

namespace autoseal::registration {
namespace {

CameraModel webcam() { return testing::distorted_webcam(); }

// Camera 700 mm above (220, -160), tilted 6 degrees: photo y runs toward the field's -Y.
TablePose tilted_pose() {
  const double t = 6 * CV_PI / 180;
  const cv::Matx33d down(1, 0, 0, 0, -1, 0, 0, 0, -1);
  const cv::Matx33d tilt(1, 0, 0, 0, std::cos(t), -std::sin(t), 0, std::sin(t), std::cos(t));
  const cv::Matx33d r = (tilt * down).t();
  TablePose pose;
  cv::Rodrigues(r, pose.rvec);
  pose.tvec = -(r * cv::Vec3d(220, -160, 700));
  return pose;
}

// A Gaussian spot (sigma 1.2 px) centred exactly at `at`.
void add_spot(cv::Mat& photo, cv::Point2d at) {
  for (int y = static_cast<int>(at.y) - 6; y <= static_cast<int>(at.y) + 6; ++y) {
    for (int x = static_cast<int>(at.x) - 6; x <= static_cast<int>(at.x) + 6; ++x) {
      const double d2 = (x - at.x) * (x - at.x) + (y - at.y) * (y - at.y);
      photo.at<float>(y, x) += static_cast<float>(200.0 * std::exp(-d2 / (2 * 1.2 * 1.2)));
    }
  }
}

// The intensity-weighted centroid of the view around `near_px`.
cv::Point2d centroid(const cv::Mat& view, cv::Point2d near_px, int radius) {
  double sum = 0, sx = 0, sy = 0;
  for (int y = static_cast<int>(near_px.y) - radius; y <= static_cast<int>(near_px.y) + radius; ++y) {
    for (int x = static_cast<int>(near_px.x) - radius; x <= static_cast<int>(near_px.x) + radius; ++x) {
      const double w = view.at<float>(y, x);
      sum += w;
      sx += w * x;
      sy += w * y;
    }
  }
  return {sx / sum, sy / sum};
}

TEST(PlaneView, PointsAtThePlanesHeightAppearAtTheirFieldPositions) {
  const CameraModel camera = webcam();
  const TablePose pose = tilted_pose();
  for (const double h : {0.0, 120.0, 220.0}) {
    const std::vector<cv::Point3d> points = {{30, -25, h}, {370, -40, h}, {200, -150, h}, {45, -275, h}, {360, -270, h}};
    std::vector<cv::Point2d> px;
    cv::projectPoints(points, pose.rvec, pose.tvec, camera.camera_matrix, camera.distortion, px);
    cv::Mat photo(camera.image_size, CV_32F, cv::Scalar(0));
    for (const cv::Point2d& p : px) {
      ASSERT_TRUE(cv::Rect(10, 10, 1260, 940).contains(p)) << p;
      add_spot(photo, p);
    }
    const PlaneView view = view_plane(photo, camera, pose, {0, 0}, {400, 300}, 0.5, h);
    ASSERT_EQ(view.image.size(), cv::Size(800, 600));
    for (const cv::Point3d& p : points) {
      // The view pixel whose centre is the point: (x - x0) / s, (y0 - y) / s.
      const cv::Point2d expected(p.x / 0.5, -p.y / 0.5);
      const cv::Point2d found = view.to_mm(centroid(view.image, expected, 8));
      EXPECT_NEAR(found.x, p.x, 0.05) << "h " << h;
      EXPECT_NEAR(found.y, p.y, 0.05) << "h " << h;
    }
  }
}

TEST(PlaneView, RaysThatLeaveThePhotoAreBlack) {
  const CameraModel camera = webcam();
  cv::Mat photo(camera.image_size, CV_8UC1, cv::Scalar(255));
  // Far beyond the field: outside the camera's view.
  const PlaneView view = view_plane(photo, camera, tilted_pose(), {2000, 2000}, {50, 50}, 1.0, 0.0);
  EXPECT_EQ(cv::countNonZero(view.image), 0);
  const PlaneView inside = view_plane(photo, camera, tilted_pose(), {100, -100}, {50, 50}, 1.0, 0.0);
  EXPECT_EQ(cv::countNonZero(inside.image), 50 * 50);
}

}  // namespace
}  // namespace autoseal::registration
