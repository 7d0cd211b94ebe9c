#include "autoseal/vision/overlay.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include <opencv2/imgproc.hpp>

namespace autoseal::vision {

namespace {

constexpr int kShift = 4;  // sub-pixel drawing
const cv::Scalar kOutlineColour(60, 220, 60);     // green: detected outline
const cv::Scalar kPathColour(40, 90, 255);        // orange-red: lattice path
const cv::Scalar kStartColour(255, 255, 0);       // cyan: start
const cv::Scalar kArrowColour(0, 255, 255);       // yellow: direction

cv::Point fixed(cv::Point2d p) {
  return cv::Point(static_cast<int>(std::lround(p.x * (1 << kShift))), static_cast<int>(std::lround(p.y * (1 << kShift))));
}

}  // namespace

cv::Mat render_overlay(const cv::Mat& photo, const SealpathResult& result, const std::string& source, int max_width) {
  cv::Mat canvas;
  if (photo.channels() == 1) {
    cv::cvtColor(photo, canvas, cv::COLOR_GRAY2BGR);
  } else {
    canvas = photo.clone();
  }
  double zoom = 1.0;
  if (canvas.cols > max_width) {
    zoom = static_cast<double>(max_width) / canvas.cols;
    cv::resize(canvas, canvas, cv::Size(), zoom, zoom, cv::INTER_AREA);
  } else if (canvas.cols < 640) {
    zoom = 640.0 / canvas.cols;  // small photos are enlarged so lines and legend stay readable
    cv::resize(canvas, canvas, cv::Size(), zoom, zoom, cv::INTER_NEAREST);
  }
  // Dim the photo a little so the drawing stands out.
  canvas.convertTo(canvas, -1, 0.75, 0);
  const double unit = std::max(1.0, canvas.cols / 800.0);  // line width scale
  const int thin = std::max(1, static_cast<int>(std::lround(unit)));
  const int thick = std::max(2, static_cast<int>(std::lround(2 * unit)));
  auto to_canvas_px = [&](cv::Point2d px) { return cv::Point2d((px.x + 0.5) * zoom - 0.5, (px.y + 0.5) * zoom - 0.5); };
  auto mm_to_canvas = [&](cv::Point2d mm) { return to_canvas_px(cv::Point2d(mm.x / result.mm_per_px, -mm.y / result.mm_per_px)); };

  std::vector<cv::Point> outline;
  outline.reserve(result.outline_px.size());
  for (const cv::Point2d& p : result.outline_px) outline.push_back(fixed(to_canvas_px(p)));
  if (!outline.empty()) {
    cv::polylines(canvas, std::vector<std::vector<cv::Point>>{outline}, true, kOutlineColour, thin, cv::LINE_AA, kShift);
  }
  std::vector<cv::Point> path;
  path.reserve(result.lattice.size());
  for (const LatticePoint& q : result.lattice) path.push_back(fixed(mm_to_canvas(cv::Point2d(q) * result.step_mm)));
  if (!path.empty()) {
    cv::polylines(canvas, std::vector<std::vector<cv::Point>>{path}, true, kPathColour, thin, cv::LINE_AA, kShift);
    // Direction arrows: about 16 along the path.
    const size_t every = std::max<size_t>(4, result.lattice.size() / 16);
    const double arrow_length = 18.0 * unit;
    for (size_t i = every / 2; i + 1 < result.lattice.size(); i += every) {
      const cv::Point2d a = mm_to_canvas(cv::Point2d(result.lattice[i]) * result.step_mm);
      const size_t ahead = std::min(result.lattice.size() - 1, i + std::max<size_t>(2, every / 4));
      const cv::Point2d b = mm_to_canvas(cv::Point2d(result.lattice[ahead]) * result.step_mm);
      const cv::Point2d d = b - a;
      const double length = std::hypot(d.x, d.y);
      if (length < 1e-6) continue;
      const cv::Point2d tip = a + d * (arrow_length / length);
      cv::arrowedLine(canvas, fixed(a), fixed(tip), kArrowColour, thick, cv::LINE_AA, kShift, 0.45);
    }
    const cv::Point2d start = mm_to_canvas(result.start_mm);
    cv::circle(canvas, fixed(start), static_cast<int>(std::lround(7 * unit * (1 << kShift))), kStartColour, thick, cv::LINE_AA, kShift);
    cv::putText(canvas, "start", cv::Point(static_cast<int>(start.x + 10 * unit), static_cast<int>(start.y - 10 * unit)),
                cv::FONT_HERSHEY_SIMPLEX, 0.5 * unit, kStartColour, thin, cv::LINE_AA);
  }

  char lines[6][160];
  std::snprintf(lines[0], sizeof lines[0], "%s", source.c_str());
  std::snprintf(lines[1], sizeof lines[1], "method %s   %s from start", to_string(result.method),
                result.direction == PathDirection::kClockwise ? "clockwise" : "counter-clockwise");
  std::snprintf(lines[2], sizeof lines[2], "%zu codes   length %.1f mm", result.codes.size(), result.length_mm);
  std::snprintf(lines[3], sizeof lines[3], "%.4g mm/px   step %.4g mm   inset %.4g mm", result.mm_per_px, result.step_mm, result.inset_mm);
  std::snprintf(lines[4], sizeof lines[4], "start (%.2f, %.2f) mm", result.start_mm.x, result.start_mm.y);
  std::snprintf(lines[5], sizeof lines[5], "green: detected edge   red: robot path");
  const double font = 0.5 * unit;
  const int line_height = static_cast<int>(std::lround(20 * unit));
  const int box_width = static_cast<int>(std::lround(330 * unit));
  const cv::Rect box(static_cast<int>(6 * unit), static_cast<int>(6 * unit), std::min(box_width, canvas.cols - 12),
                     std::min(line_height * 6 + static_cast<int>(10 * unit), canvas.rows - 12));
  cv::Mat region = canvas(box);
  region.convertTo(region, -1, 0.3, 0);
  for (int i = 0; i < 6; ++i) {
    const cv::Scalar colour = i == 5 ? cv::Scalar(200, 200, 200) : cv::Scalar(255, 255, 255);
    cv::putText(canvas, lines[i], cv::Point(box.x + static_cast<int>(6 * unit), box.y + line_height * (i + 1)),
                cv::FONT_HERSHEY_SIMPLEX, font, colour, thin, cv::LINE_AA);
  }
  return canvas;
}

}  // namespace autoseal::vision
