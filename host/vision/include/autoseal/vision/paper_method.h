// Stage 3 (`--method paper`): the paper's localisation and scan, kept faithful so it can be compared.
// Integral projections of the edge image bound the part; a quadrant scan lists the outermost edge
// pixels clockwise from the left-most one; the pixel-connector filter makes every step 8-connected.
// Limits: each column must cross the outline once above and once below the centre row (no overhangs,
// no U shapes opening up or down), and anything with edges inside the projection box is taken for
// the part (stray objects, shadows).
#ifndef AUTOSEAL_VISION_PAPER_METHOD_H
#define AUTOSEAL_VISION_PAPER_METHOD_H

#include <vector>

#include <opencv2/core.hpp>

namespace autoseal::vision {

// Inclusive pixel bounds of the part found from the projections.
struct ProjectionBox {
  int x1 = 0;
  int x2 = -1;
  int y1 = 0;
  int y2 = -1;
  bool empty() const { return x2 < x1 || y2 < y1; }
};

// IPF_v(x) = sum over y of E(x, y), IPF_h(y) = sum over x of E(x, y) (E = 1 on edge pixels). The box
// spans the first to the last index where a projection reaches xi = max(2, xi_fraction * its peak)
// (the "rapid change" of the paper, with the small constant made relative to the part's size), widened
// outwards while the projection stays non-zero: the few edge pixels of an ear tip or a rounded corner
// belong to the part, an isolated stray pixel (a zero row or column away) does not.
ProjectionBox localise_by_projection(const cv::Mat& edges, double xi_fraction = 0.05);

// The paper's section II.D scan inside `box`, split at its centre (cx, cy): per column, the topmost
// edge pixel and the edge pixels directly below it (down to cy) form the upper run, the bottom-most and
// those directly above it (up to cy) the lower run. Quadrant II (x < cx) lists upper runs bottom to
// top, quadrant I top to bottom, both for x increasing; quadrant IV lists lower runs top to bottom and
// quadrant III bottom to top, for x decreasing. The list starts at the left-most pixel, clockwise
// (in the Y-up frame), not closed (the last pixel is not repeated).
std::vector<cv::Point> quadrant_scan(const cv::Mat& edges, const ProjectionBox& box);

// The pixel-connector filter of the paper (Figure 12): wherever consecutive pixels are more than one
// apart in x or y, insert connectors (x0 +/- 1, y0 +/- 1 toward the next pixel) until they are
// 8-neighbours; also across the closing step from the last pixel back to the first. Repeated pixels are
// dropped. The result is a closed ring (first pixel not repeated at the end).
std::vector<cv::Point> connect_pixels(const std::vector<cv::Point>& pixels);

}  // namespace autoseal::vision

#endif  // AUTOSEAL_VISION_PAPER_METHOD_H
