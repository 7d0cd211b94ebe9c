// The overlay a user checks at a glance: photo, detected outline, lattice path, start point, direction
// arrows and a legend (count, length, mm/px, method).
#ifndef AUTOSEAL_VISION_OVERLAY_H
#define AUTOSEAL_VISION_OVERLAY_H

#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "autoseal/vision/pipeline.h"

namespace autoseal::vision {

// `photo` is the loaded photo (CV_8UC1 or CV_8UC3) the result came from. The overlay is shrunk to at
// most `max_width` px wide so a 12 MP photo gives a PNG of reasonable size.
cv::Mat render_overlay(const cv::Mat& photo, const SealpathResult& result, const std::string& source,
                       int max_width = 1600);

// The parts every overlay is drawn with (field mode's above, registration's in host/registration).
// The photo, dimmed, at most `max_width` px wide (small photos enlarged to 640): photo pixel p is
// canvas point (p + 0.5) zoom - 0.5; `unit` scales line widths and text with the canvas.
struct OverlayCanvas {
  cv::Mat image;
  double zoom = 1.0;
  double unit = 1.0;
  cv::Point2d from_photo(cv::Point2d px) const { return {(px.x + 0.5) * zoom - 0.5, (px.y + 0.5) * zoom - 0.5}; }
};
OverlayCanvas overlay_canvas(const cv::Mat& photo, int max_width);
// A closed polyline in canvas points (the detected edge green, the path red).
void draw_outline(OverlayCanvas& canvas, const std::vector<cv::Point2d>& points);
// The robot's path in canvas points, closed, with about 16 arrows along it and the start marked.
void draw_path(OverlayCanvas& canvas, const std::vector<cv::Point2d>& points, cv::Point2d start);
// The legend box at the top left: the lines in white, the last one (the colour key) in grey.
void draw_legend(OverlayCanvas& canvas, const std::vector<std::string>& lines);

}  // namespace autoseal::vision

#endif  // AUTOSEAL_VISION_OVERLAY_H
