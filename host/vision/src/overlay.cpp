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

OverlayCanvas overlay_canvas(const cv::Mat& photo, int max_width) {
  OverlayCanvas c;
  if (photo.channels() == 1) {
    cv::cvtColor(photo, c.image, cv::COLOR_GRAY2BGR);
  } else {
    c.image = photo.clone();
  }
  if (c.image.cols > max_width) {
    c.zoom = static_cast<double>(max_width) / c.image.cols;
    cv::resize(c.image, c.image, cv::Size(), c.zoom, c.zoom, cv::INTER_AREA);
  } else if (c.image.cols < 640) {
    c.zoom = 640.0 / c.image.cols;  // small photos are enlarged so lines and legend stay readable
    cv::resize(c.image, c.image, cv::Size(), c.zoom, c.zoom, cv::INTER_NEAREST);
  }
  // Dim the photo a little so the drawing stands out.
  c.image.convertTo(c.image, -1, 0.75, 0);
  c.unit = std::max(1.0, c.image.cols / 800.0);
  return c;
}

namespace {

int thin_of(const OverlayCanvas& c) { return std::max(1, static_cast<int>(std::lround(c.unit))); }
int thick_of(const OverlayCanvas& c) { return std::max(2, static_cast<int>(std::lround(2 * c.unit))); }

void closed_polyline(OverlayCanvas& c, const std::vector<cv::Point2d>& points, const cv::Scalar& colour) {
  std::vector<cv::Point> fixed_points;
  fixed_points.reserve(points.size());
  for (const cv::Point2d& p : points) fixed_points.push_back(fixed(p));
  if (!fixed_points.empty()) {
    cv::polylines(c.image, std::vector<std::vector<cv::Point>>{fixed_points}, true, colour, thin_of(c), cv::LINE_AA, kShift);
  }
}

}  // namespace

void draw_outline(OverlayCanvas& c, const std::vector<cv::Point2d>& points) { closed_polyline(c, points, kOutlineColour); }

void draw_path(OverlayCanvas& c, const std::vector<cv::Point2d>& points, cv::Point2d start) {
  if (points.empty()) return;
  closed_polyline(c, points, kPathColour);
  // Direction arrows: about 16 along the path.
  const size_t every = std::max<size_t>(4, points.size() / 16);
  const double arrow_length = 18.0 * c.unit;
  for (size_t i = every / 2; i + 1 < points.size(); i += every) {
    const cv::Point2d a = points[i];
    const cv::Point2d b = points[std::min(points.size() - 1, i + std::max<size_t>(2, every / 4))];
    const cv::Point2d d = b - a;
    const double length = std::hypot(d.x, d.y);
    if (length < 1e-6) continue;
    const cv::Point2d tip = a + d * (arrow_length / length);
    cv::arrowedLine(c.image, fixed(a), fixed(tip), kArrowColour, thick_of(c), cv::LINE_AA, kShift, 0.45);
  }
  cv::circle(c.image, fixed(start), static_cast<int>(std::lround(7 * c.unit * (1 << kShift))), kStartColour, thick_of(c),
             cv::LINE_AA, kShift);
  cv::putText(c.image, "start", cv::Point(static_cast<int>(start.x + 10 * c.unit), static_cast<int>(start.y - 10 * c.unit)),
              cv::FONT_HERSHEY_SIMPLEX, 0.5 * c.unit, kStartColour, thin_of(c), cv::LINE_AA);
}

void draw_legend(OverlayCanvas& c, const std::vector<std::string>& lines) {
  const double font = 0.5 * c.unit;
  const int count = static_cast<int>(lines.size());
  const int line_height = static_cast<int>(std::lround(20 * c.unit));
  int widest = 0;
  for (const std::string& line : lines) {
    int baseline = 0;
    widest = std::max(widest, cv::getTextSize(line, cv::FONT_HERSHEY_SIMPLEX, font, thin_of(c), &baseline).width);
  }
  const int box_width = std::max(static_cast<int>(std::lround(330 * c.unit)), widest + static_cast<int>(12 * c.unit));
  const cv::Rect box(static_cast<int>(6 * c.unit), static_cast<int>(6 * c.unit), std::min(box_width, c.image.cols - 12),
                     std::min(line_height * count + static_cast<int>(10 * c.unit), c.image.rows - 12));
  cv::Mat region = c.image(box);
  region.convertTo(region, -1, 0.3, 0);
  for (int i = 0; i < count; ++i) {
    const cv::Scalar colour = i == count - 1 ? cv::Scalar(200, 200, 200) : cv::Scalar(255, 255, 255);
    cv::putText(c.image, lines[static_cast<size_t>(i)], cv::Point(box.x + static_cast<int>(6 * c.unit), box.y + line_height * (i + 1)),
                cv::FONT_HERSHEY_SIMPLEX, font, colour, thin_of(c), cv::LINE_AA);
  }
}

cv::Mat render_overlay(const cv::Mat& photo, const SealpathResult& result, const std::string& source, int max_width) {
  OverlayCanvas canvas = overlay_canvas(photo, max_width);
  auto mm_to_canvas = [&](cv::Point2d mm) { return canvas.from_photo(cv::Point2d(mm.x / result.mm_per_px, -mm.y / result.mm_per_px)); };
  std::vector<cv::Point2d> outline;
  outline.reserve(result.outline_px.size());
  for (const cv::Point2d& p : result.outline_px) outline.push_back(canvas.from_photo(p));
  draw_outline(canvas, outline);
  std::vector<cv::Point2d> path;
  path.reserve(result.lattice.size());
  for (const LatticePoint& q : result.lattice) path.push_back(mm_to_canvas(cv::Point2d(q) * result.step_mm));
  draw_path(canvas, path, mm_to_canvas(result.start_mm));

  char lines[6][160];
  std::snprintf(lines[0], sizeof lines[0], "%s", source.c_str());
  std::snprintf(lines[1], sizeof lines[1], "method %s   %s from start", to_string(result.method),
                result.direction == PathDirection::kClockwise ? "clockwise" : "counter-clockwise");
  std::snprintf(lines[2], sizeof lines[2], "%zu codes   length %.1f mm", result.codes.size(), result.length_mm);
  std::snprintf(lines[3], sizeof lines[3], "%.4g mm/px   step %.4g mm   inset %.4g mm", result.mm_per_px, result.step_mm, result.inset_mm);
  std::snprintf(lines[4], sizeof lines[4], "start (%.2f, %.2f) mm", result.start_mm.x, result.start_mm.y);
  std::snprintf(lines[5], sizeof lines[5], "green: detected edge   red: robot path");
  draw_legend(canvas, std::vector<std::string>(std::begin(lines), std::end(lines)));
  return canvas.image;
}

}  // namespace autoseal::vision
