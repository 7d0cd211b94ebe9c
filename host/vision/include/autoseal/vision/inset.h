// Stage 8 (`--inset MM`): the bead runs inside the edge; offset the closed outline inward.
#ifndef AUTOSEAL_VISION_INSET_H
#define AUTOSEAL_VISION_INSET_H

#include <vector>

#include <opencv2/core.hpp>

namespace autoseal::vision {

// The boundary of the set of points of the outline's interior at least `inset_mm` from its edge (an
// exact Euclidean offset: straight edges move in parallel, convex corners stay sharp, concave corners
// become arcs). Computed on a raster of `resolution_mm` with a precise distance transform; the error is
// about resolution_mm / 2. If the inset splits the part, the largest piece is kept. Throws
// VisionError(kBadOption) when nothing is left (inset wider than half the part).
std::vector<cv::Point2d> inset_outline(const std::vector<cv::Point2d>& outline_mm, double inset_mm,
                                       double resolution_mm);

}  // namespace autoseal::vision

#endif  // AUTOSEAL_VISION_INSET_H
