// Test fixture: photos of a chessboard through a KNOWN camera (K, distortion, pose), for the
// calibration tests. The board's squares are projected with cv::projectPoints (each edge subdivided,
// so the distortion bends it as a lens would) and filled as polygons at a multiple of the output
// resolution, then shrunk with INTER_AREA: anti-aliased edges, exact corners.
#ifndef AUTOSEAL_TESTS_REGISTRATION_CHESSBOARD_RENDER_H
#define AUTOSEAL_TESTS_REGISTRATION_CHESSBOARD_RENDER_H

#include <vector>

#include <opencv2/core.hpp>

namespace autoseal::test {

struct ChessboardCamera {
  cv::Matx33d camera_matrix;
  cv::Mat distortion;  // 1 x N, CV_64F (OpenCV's order: k1 k2 p1 p2 k3 ...)
  cv::Size image_size;
};

struct ChessboardPose {
  cv::Vec3d rvec;  // board frame -> camera (x_cam = R x_board + t), mm
  cv::Vec3d tvec;
};

struct ChessboardSpec {
  int cols = 9;            // inner corners
  int rows = 6;
  double square_mm = 25.0;
};

// A grey (CV_8UC1) photo of the board: black and white squares on a white sheet with a margin of one
// square, on a mid-grey table. Inner corner (c, r) is at (c * square, r * square, 0) of the board
// frame, as registration::board_object_points has it. `supersample` is the rendering's multiple.
cv::Mat render_chessboard(const ChessboardCamera& camera, const ChessboardPose& pose, const ChessboardSpec& board,
                          int supersample = 4);

// A pose that puts the board's centre at `centre_mm` (camera frame) tilted by `tilt_x_deg` about
// the camera's x axis and `tilt_y_deg` about its y axis, turned by `roll_deg` about its normal.
ChessboardPose board_pose(const ChessboardSpec& board, cv::Vec3d centre_mm, double tilt_x_deg, double tilt_y_deg,
                          double roll_deg);

// Twelve poses a user should photograph (docs/vision.md, calibration_views.png): the board in the
// middle, tilted by 30 to 35 degrees each way, in every corner and along every edge of the frame, at
// 540 to 700 mm from a camera of about 1150 px focal length (1280 x 960).
std::vector<ChessboardPose> calibration_poses(const ChessboardSpec& board);

}  // namespace autoseal::test

#endif  // AUTOSEAL_TESTS_REGISTRATION_CHESSBOARD_RENDER_H
