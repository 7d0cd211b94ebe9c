#include "autoseal/vision/inset.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include <opencv2/imgproc.hpp>

#include "autoseal/vision/vision_error.h"

namespace autoseal::vision {

std::vector<cv::Point2d> inset_outline(const std::vector<cv::Point2d>& outline_mm, double inset_mm,
                                       double resolution_mm) {
  if (inset_mm <= 0.0 || outline_mm.size() < 3) {
    return outline_mm;
  }
  double min_x = outline_mm[0].x;
  double max_x = min_x;
  double min_y = outline_mm[0].y;
  double max_y = min_y;
  for (const cv::Point2d& p : outline_mm) {
    min_x = std::min(min_x, p.x);
    max_x = std::max(max_x, p.x);
    min_y = std::min(min_y, p.y);
    max_y = std::max(max_y, p.y);
  }
  const double q = resolution_mm;
  const double margin = 2.0 * q;
  // Raster pixel (u, v) has its centre at (x0 + u q, y0 - v q): Y up in mm, rows down in the raster.
  const double x0 = min_x - margin;
  const double y0 = max_y + margin;
  const int cols = static_cast<int>(std::ceil((max_x - min_x + 2 * margin) / q)) + 1;
  const int rows = static_cast<int>(std::ceil((max_y - min_y + 2 * margin) / q)) + 1;
  constexpr int kShift = 8;
  std::vector<cv::Point> polygon;
  polygon.reserve(outline_mm.size());
  for (const cv::Point2d& p : outline_mm) {
    polygon.emplace_back(static_cast<int>(std::lround((p.x - x0) / q * (1 << kShift))),
                         static_cast<int>(std::lround((y0 - p.y) / q * (1 << kShift))));
  }
  cv::Mat mask = cv::Mat::zeros(rows, cols, CV_8UC1);
  cv::fillPoly(mask, std::vector<std::vector<cv::Point>>{polygon}, cv::Scalar(255), cv::LINE_8, kShift);
  cv::Mat distance;
  cv::distanceTransform(mask, distance, cv::DIST_L2, cv::DIST_MASK_PRECISE, CV_32F);
  // A pixel centre at distance d (px) from the nearest outside centre is about d - 0.5 px from the edge.
  cv::Mat kept;
  cv::compare(distance, static_cast<float>(inset_mm / q + 0.5), kept, cv::CMP_GE);
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(kept, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
  if (contours.empty()) {
    std::ostringstream message;
    message << "--inset " << inset_mm << " mm leaves nothing of the part (it is narrower than twice the inset)";
    throw VisionError(VisionErrorKind::kBadOption, message.str());
  }
  const auto largest = std::max_element(contours.begin(), contours.end(), [](const auto& a, const auto& b) {
    return cv::contourArea(a) < cv::contourArea(b);
  });
  if (largest->size() < 3 || cv::contourArea(*largest) * q * q < 4.0 * q * q) {
    throw VisionError(VisionErrorKind::kBadOption, "--inset leaves too little of the part for a path");
  }
  // The kept region's boundary lies half a raster pixel outside its pixel centres: push each point
  // out along the gradient of the distance field.
  std::vector<cv::Point2d> out;
  out.reserve(largest->size());
  const size_t n = largest->size();
  for (size_t i = 0; i < n; ++i) {
    const cv::Point a = (*largest)[(i + n - 1) % n];
    const cv::Point b = (*largest)[(i + 1) % n];
    const cv::Point c = (*largest)[i];
    cv::Point2d t(b.x - a.x, b.y - a.y);
    const double length = std::hypot(t.x, t.y);
    cv::Point2d px(c.x, c.y);
    if (length > 0) {
      // Outward is toward lower distance; pick the side of the tangent where the distance is lower.
      cv::Point2d normal(t.y / length, -t.x / length);
      const cv::Point probe_plus(static_cast<int>(std::lround(c.x + normal.x)), static_cast<int>(std::lround(c.y + normal.y)));
      const cv::Point probe_minus(static_cast<int>(std::lround(c.x - normal.x)), static_cast<int>(std::lround(c.y - normal.y)));
      const cv::Rect inside(0, 0, cols, rows);
      if (inside.contains(probe_plus) && inside.contains(probe_minus) &&
          distance.at<float>(probe_plus) > distance.at<float>(probe_minus)) {
        normal = -normal;
      }
      px += normal * 0.5;
    }
    out.emplace_back(x0 + px.x * q, y0 - px.y * q);
  }
  return out;
}

}  // namespace autoseal::vision
