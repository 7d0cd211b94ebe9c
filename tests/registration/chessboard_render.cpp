#include "chessboard_render.h"

#include <cmath>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

namespace autoseal::test {

namespace {

constexpr int kEdgeSteps = 16;  // points per projected edge
constexpr int kShift = 8;       // fillPoly's fractional bits

// The outline of the board-frame rectangle [x0, x1] x [y0, y1], each edge subdivided, projected
// into the supersampled image.
std::vector<cv::Point> projected_rectangle(double x0, double y0, double x1, double y1, const ChessboardPose& pose,
                                           const cv::Matx33d& k, const cv::Mat& d) {
  std::vector<cv::Point3d> outline;
  const double xs[4] = {x0, x1, x1, x0};
  const double ys[4] = {y0, y0, y1, y1};
  for (int e = 0; e < 4; ++e) {
    for (int s = 0; s < kEdgeSteps; ++s) {
      const double t = static_cast<double>(s) / kEdgeSteps;
      outline.emplace_back(xs[e] + t * (xs[(e + 1) % 4] - xs[e]), ys[e] + t * (ys[(e + 1) % 4] - ys[e]), 0.0);
    }
  }
  std::vector<cv::Point2d> image;
  cv::projectPoints(outline, pose.rvec, pose.tvec, k, d, image);
  std::vector<cv::Point> polygon;
  polygon.reserve(image.size());
  for (const cv::Point2d& p : image) {
    polygon.emplace_back(static_cast<int>(std::lround(p.x * (1 << kShift))), static_cast<int>(std::lround(p.y * (1 << kShift))));
  }
  return polygon;
}

}  // namespace

cv::Mat render_chessboard(const ChessboardCamera& camera, const ChessboardPose& pose, const ChessboardSpec& board,
                          int supersample) {
  CV_Assert(supersample >= 1);
  const double s = supersample;
  // Output pixel u covers supersampled pixels s u .. s u + s - 1, whose mean sits at s u + (s - 1) / 2.
  cv::Matx33d k = camera.camera_matrix;
  k(0, 0) *= s;
  k(1, 1) *= s;
  k(0, 1) *= s;
  k(0, 2) = k(0, 2) * s + (s - 1) / 2;
  k(1, 2) = k(1, 2) * s + (s - 1) / 2;
  cv::Mat big(camera.image_size.height * supersample, camera.image_size.width * supersample, CV_8U, cv::Scalar(110));
  const double q = board.square_mm;
  // The white sheet: the squares (cols + 1) x (rows + 1) from (-q, -q), and one square of margin.
  cv::fillPoly(big, std::vector<std::vector<cv::Point>>{projected_rectangle(-2 * q, -2 * q, (board.cols + 1) * q,
                                                                            (board.rows + 1) * q, pose, k, camera.distortion)},
               cv::Scalar(235), cv::LINE_8, kShift);
  std::vector<std::vector<cv::Point>> black;
  for (int r = -1; r < board.rows; ++r) {
    for (int c = -1; c < board.cols; ++c) {
      if (((r + c) & 1) != 0) continue;
      black.push_back(projected_rectangle(c * q, r * q, (c + 1) * q, (r + 1) * q, pose, k, camera.distortion));
    }
  }
  cv::fillPoly(big, black, cv::Scalar(25), cv::LINE_8, kShift);
  cv::Mat photo;
  cv::resize(big, photo, camera.image_size, 0, 0, cv::INTER_AREA);
  return photo;
}

ChessboardPose board_pose(const ChessboardSpec& board, cv::Vec3d centre_mm, double tilt_x_deg, double tilt_y_deg,
                          double roll_deg) {
  const double deg = CV_PI / 180.0;
  auto rotation = [](cv::Vec3d axis_angle) {
    cv::Matx33d r;
    cv::Rodrigues(axis_angle, r);
    return r;
  };
  const cv::Matx33d r = rotation({tilt_x_deg * deg, 0, 0}) * rotation({0, tilt_y_deg * deg, 0}) *
                        rotation({0, 0, roll_deg * deg});
  const cv::Vec3d centre((board.cols - 1) * board.square_mm / 2, (board.rows - 1) * board.square_mm / 2, 0);
  ChessboardPose pose;
  cv::Rodrigues(r, pose.rvec);
  pose.tvec = centre_mm - r * centre;
  return pose;
}

std::vector<ChessboardPose> calibration_poses(const ChessboardSpec& board) {
  struct Placement {
    double x, y, z, tilt_x, tilt_y, roll;
  };
  const Placement placements[] = {
      {0, 0, 600, 0, 0, 0},          {0, 0, 540, 30, 0, 5},        {0, 0, 540, 0, -35, -5},
      {-175, -130, 600, 20, 20, 0},  {175, -130, 600, 20, -20, 8}, {175, 130, 600, -20, -20, 0},
      {-175, 130, 600, -20, 20, -8}, {0, -140, 620, 30, 0, 0},     {0, 140, 620, -30, 0, 0},
      {-190, 0, 600, 0, 30, 90},     {190, 0, 600, 0, -30, 90},    {0, 0, 700, 15, 15, 30},
  };
  std::vector<ChessboardPose> poses;
  for (const Placement& p : placements) poses.push_back(board_pose(board, {p.x, p.y, p.z}, p.tilt_x, p.tilt_y, p.roll));
  return poses;
}

}  // namespace autoseal::test
