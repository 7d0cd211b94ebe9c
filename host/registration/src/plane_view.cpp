#include "autoseal/registration/plane_view.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

namespace autoseal::registration {

namespace {

// The photo position of every view pixel is projected exactly on a grid this many px apart and
// interpolated bilinearly in between: the projection is smooth at this scale (a 1280 x 960 webcam
// with k1 = -0.3: well under 0.01 px of difference), and projecting every pixel of a 12 MP view
// would cost more than the rest of sealpath.
constexpr int kGridPx = 8;

}  // namespace

PlaneView view_plane(const cv::Mat& photo, const CameraModel& camera, const TablePose& pose, cv::Point2d origin_mm,
                     cv::Size2d size_mm, double mm_per_px, double z_mm) {
  CV_Assert(!photo.empty() && mm_per_px > 0.0 && size_mm.width > 0.0 && size_mm.height > 0.0);
  PlaneView view;
  view.origin_mm = origin_mm;
  view.mm_per_px = mm_per_px;
  view.z_mm = z_mm;
  const int cols = std::max(1, static_cast<int>(std::lround(size_mm.width / mm_per_px)));
  const int rows = std::max(1, static_cast<int>(std::lround(size_mm.height / mm_per_px)));
  // Grid nodes at view pixels 0, kGridPx, 2 kGridPx, ... up to and past the last pixel.
  const int grid_cols = (cols - 1) / kGridPx + 2;
  const int grid_rows = (rows - 1) / kGridPx + 2;
  std::vector<cv::Point3d> nodes;
  nodes.reserve(static_cast<size_t>(grid_cols) * static_cast<size_t>(grid_rows));
  for (int j = 0; j < grid_rows; ++j) {
    for (int i = 0; i < grid_cols; ++i) {
      const cv::Point2d field = view.to_mm(cv::Point2d(i * kGridPx, j * kGridPx));
      nodes.emplace_back(field.x, field.y, z_mm);
    }
  }
  std::vector<cv::Point2d> projected;
  cv::projectPoints(nodes, pose.rvec, pose.tvec, camera.camera_matrix, camera.distortion, projected);
  cv::Mat grid_x(grid_rows, grid_cols, CV_32F), grid_y(grid_rows, grid_cols, CV_32F);
  for (int j = 0; j < grid_rows; ++j) {
    for (int i = 0; i < grid_cols; ++i) {
      const cv::Point2d& p = projected[static_cast<size_t>(j * grid_cols + i)];
      grid_x.at<float>(j, i) = static_cast<float>(p.x);
      grid_y.at<float>(j, i) = static_cast<float>(p.y);
    }
  }
  // Bilinear between nodes: view pixel (u, v) lies at grid position (u / kGridPx, v / kGridPx).
  cv::Mat map_x(rows, cols, CV_32F), map_y(rows, cols, CV_32F);
  for (int v = 0; v < rows; ++v) {
    const int j = v / kGridPx;
    const float fy = static_cast<float>(v - j * kGridPx) / kGridPx;
    float* mx = map_x.ptr<float>(v);
    float* my = map_y.ptr<float>(v);
    const float* x0 = grid_x.ptr<float>(j);
    const float* x1 = grid_x.ptr<float>(j + 1);
    const float* y0 = grid_y.ptr<float>(j);
    const float* y1 = grid_y.ptr<float>(j + 1);
    for (int u = 0; u < cols; ++u) {
      const int i = u / kGridPx;
      const float fx = static_cast<float>(u - i * kGridPx) / kGridPx;
      const auto lerp2 = [&](const float* a, const float* b) {
        const float top = a[i] + (a[i + 1] - a[i]) * fx;
        const float bottom = b[i] + (b[i + 1] - b[i]) * fx;
        return top + (bottom - top) * fy;
      };
      mx[u] = lerp2(x0, x1);
      my[u] = lerp2(y0, y1);
    }
  }
  cv::remap(photo, view.image, map_x, map_y, cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar::all(0));
  return view;
}

}  // namespace autoseal::registration
