// Stage 5: pixel <-> field coordinates. The field is the L x W mm area the photo covers; origin at its
// top-left corner, X right, Y up (so Y <= 0); pixel (i, j) -> (i * r, -j * r) with r = L / l.
#ifndef AUTOSEAL_VISION_FIELD_FRAME_H
#define AUTOSEAL_VISION_FIELD_FRAME_H

#include <opencv2/core.hpp>

namespace autoseal::vision {

struct FieldSize {
  double width_mm = 400.0;
  double height_mm = 300.0;
};

struct FieldFrame {
  double mm_per_px = 1.25;
  cv::Point2d to_mm(cv::Point2d px) const { return {px.x * mm_per_px, -px.y * mm_per_px}; }
  cv::Point2d to_px(cv::Point2d mm) const { return {mm.x / mm_per_px, -mm.y / mm_per_px}; }
};

// r = width_mm / cols (equation 1 of the paper). Throws VisionError(kBadOption) when the field is
// absurd, or when its aspect ratio differs from the photo's by more than 2 % (pixels would not be
// square, so one mm_per_px could not describe them).
FieldFrame field_frame_for(cv::Size image, FieldSize field);

}  // namespace autoseal::vision

#endif  // AUTOSEAL_VISION_FIELD_FRAME_H
