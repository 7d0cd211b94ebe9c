// The overlay a user checks at a glance: photo, detected outline, lattice path, start point, direction
// arrows and a legend (count, length, mm/px, method).
#ifndef AUTOSEAL_VISION_OVERLAY_H
#define AUTOSEAL_VISION_OVERLAY_H

#include <string>

#include <opencv2/core.hpp>

#include "autoseal/vision/pipeline.h"

namespace autoseal::vision {

// `photo` is the loaded photo (CV_8UC1 or CV_8UC3) the result came from. The overlay is shrunk to at
// most `max_width` px wide so a 12 MP photo gives a PNG of reasonable size.
cv::Mat render_overlay(const cv::Mat& photo, const SealpathResult& result, const std::string& source,
                       int max_width = 1600);

}  // namespace autoseal::vision

#endif  // AUTOSEAL_VISION_OVERLAY_H
