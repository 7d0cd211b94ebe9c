// Stage 4 (`--method contour`, the default): close small gaps in the edge map, choose the part (the
// largest closed outer region; stray small objects and every inner edge ignored), and refine its outer
// boundary to sub-pixel accuracy on the full-resolution photo.
#ifndef AUTOSEAL_VISION_CONTOUR_METHOD_H
#define AUTOSEAL_VISION_CONTOUR_METHOD_H

#include <vector>

#include <opencv2/core.hpp>

namespace autoseal::vision {

// Dilates the edge map with a (2 * radius + 1) disc, bridging gaps up to 2 * radius px in the outline
// (a closing of the thin Canny line would not: its erosion reopens them). Outer contours of the result
// lie `radius` px outside the edges; choose_part with PartRules::grown_by = radius shrinks the chosen
// region back (fill, then erode with the same disc: a closing of the filled part).
cv::Mat close_edge_gaps(const cv::Mat& edges, int radius);

struct PartRules {
  double min_area_fraction = 0.01;   // a part covers at least 1 % of the image
  double ambiguity_ratio = 0.5;      // a second region this large relative to the first is ambiguous
  double min_solidity = 4.0;         // area / perimeter (px) above which an outer contour is closed
  int border_margin = 1;             // px from the image edge that count as touching it
  int grown_by = 0;                  // the radius close_edge_gaps dilated by
};

struct PartOutline {
  std::vector<cv::Point> contour;  // outer boundary (pixel centres of the region's edge), closed
  double area = 0.0;               // px^2
  double second_area = 0.0;        // the next closed region's area (0 if none)
  bool closed = false;             // false: the largest edge structure is still an open curve
};

// Picks the part among the outer contours of `closed_edges` (findContours RETR_EXTERNAL: inner
// edges - holes, bolt heads, ribs - are inside the chosen region and never seen). Throws
// VisionError kNoPart, kPartTouchesEdge or kAmbiguousParts. When the biggest edge structure is not
// closed yet, returns closed = false so the caller may close wider gaps and try again.
PartOutline choose_part(const cv::Mat& closed_edges, const PartRules& rules = {});

// Sub-pixel outline on the full-resolution photo, from the coarse contour (working-image pixels; the
// working image is the photo shrunk by the integer `scale` with INTER_AREA). Along each contour normal,
// within +/- search_working_px, the strongest grey-level step of the part's polarity is found on the
// unsmoothed photo, and the local part and background levels are read (medians) on either side of it.
// The outline is the iso-contour of the midway level: in a band around the coarse contour a pixel is
// part when it is beyond its local midway level (the strictest of those of the contour points within
// the band's half-width, so that a background getting lighter along the edge is never part), the
// outer boundary of that binary image is traced
// (findContours) and each boundary pixel is moved to the linear-interpolated level crossing towards its
// outside 4-neighbours. A mid-level iso-contour of an area-sampled edge is unbiased on straight edges
// and arcs and is not shifted by lighting gradients or dim light; only sharp corners are cut, by about
// 0.8 sigma of the optical blur. Returns one point per working pixel, full-resolution coordinates.
std::vector<cv::Point2d> refine_outline(const cv::Mat& grey, const std::vector<cv::Point>& contour, int scale,
                                        double search_working_px = 1.75);

// Smoothing rounds sharp corners (a concave corner fills in by a pixel or two). Where the outline turns
// by more than 35 degrees within a few points, fit a line to the points on each side of the turn
// (cv::fitLine) and, if the lines meet at 25..155 degrees close to the turn, replace the rounded points
// by their intersection. Gentle curves (bolt ears, fillets) are left alone. `spacing_px` is the
// typical distance between consecutive points.
//
// Only the blur's cut is undone: a corner the outline passes further than `max_blur_cut_px` (full
// px) from is a real round (a cast fillet, a rounded corner) and stays round; both sides must also be
// lines (an arc's chord meeting a line is no corner). The default suits a focused lens (sigma about
// 0.7 px); for a blurrier view scale it with edge_blur_px.
void restore_corners(std::vector<cv::Point2d>& outline, double spacing_px, double max_blur_cut_px = 1.1);

// The optical blur of the photo along an outline (full-resolution px): the median over straight
// stretches of the 25-75 % rise of the edge, as a Gaussian sigma. 0 when too few stretches qualify.
double edge_blur_px(const cv::Mat& grey, const std::vector<cv::Point2d>& outline);

}  // namespace autoseal::vision

#endif  // AUTOSEAL_VISION_CONTOUR_METHOD_H
