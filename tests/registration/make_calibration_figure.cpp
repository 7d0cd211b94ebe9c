// Renders docs/img/calibration_views.png: the poses of calibration_poses() through a distorting
// 1280 x 960 camera, with the corners findChessboardCornersSB finds drawn (run by hand; the output
// is committed). Usage: make_calibration_figure OUT.png
#include <cstdio>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "chessboard_render.h"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: make_calibration_figure OUT.png\n");
    return 2;
  }
  using namespace autoseal::test;
  ChessboardCamera camera;
  camera.camera_matrix = cv::Matx33d(1150.0, 0, 652.5, 0, 1150.0, 471.25, 0, 0, 1);
  camera.distortion = (cv::Mat_<double>(1, 5) << -0.28, 0.10, 0.0008, -0.0006, -0.015);
  camera.image_size = cv::Size(1280, 960);
  const ChessboardSpec spec;
  const cv::Size tile(320, 240);
  constexpr int kGap = 8;
  cv::Mat sheet(3 * tile.height + 4 * kGap, 4 * tile.width + 5 * kGap, CV_8UC3, cv::Scalar(255, 255, 255));
  int i = 0;
  for (const ChessboardPose& pose : calibration_poses(spec)) {
    const cv::Mat grey = render_chessboard(camera, pose, spec);
    std::vector<cv::Point2f> corners;
    const bool found = cv::findChessboardCornersSB(grey, cv::Size(spec.cols, spec.rows), corners,
                                                   cv::CALIB_CB_NORMALIZE_IMAGE | cv::CALIB_CB_ACCURACY);
    cv::Mat colour;
    cv::cvtColor(grey, colour, cv::COLOR_GRAY2BGR);
    if (found) cv::drawChessboardCorners(colour, cv::Size(spec.cols, spec.rows), corners, found);
    cv::Mat small;
    cv::resize(colour, small, tile, 0, 0, cv::INTER_AREA);
    small.copyTo(sheet(cv::Rect(kGap + (i % 4) * (tile.width + kGap), kGap + (i / 4) * (tile.height + kGap), tile.width,
                                tile.height)));
    ++i;
  }
  return cv::imwrite(argv[1], sheet) ? 0 : 1;
}
