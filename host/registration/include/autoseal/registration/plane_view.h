// A square-on view of one plane of the field frame made from a photo: the photo resampled so that
// pixel (u, v) shows field point (x0 + u s, y0 - v s, z) for the plane's height z
// and a scale s in mm per px; rows run toward -Y like the photo's. At z = H (the part's top face)
// the top face appears at its true shape and size, wherever the camera is; that is what the
// field-mode outline finder expects (its pixel (i, j) is field point (i r, -j r): vision/field_frame.h).
#ifndef AUTOSEAL_REGISTRATION_PLANE_VIEW_H
#define AUTOSEAL_REGISTRATION_PLANE_VIEW_H

#include <opencv2/core.hpp>

#include "autoseal/registration/camera_model.h"

namespace autoseal::registration {

struct PlaneView {
  cv::Mat image;           // the photo's type; pixels whose ray leaves the photo are 0
  cv::Point2d origin_mm;   // field point of the view's top-left corner (x0, y0)
  double mm_per_px = 0.0;
  double z_mm = 0.0;

  cv::Point2d to_mm(const cv::Point2d& px) const {
    return {origin_mm.x + px.x * mm_per_px, origin_mm.y - px.y * mm_per_px};
  }
};

// The view of the field rectangle [x0, x0 + width] x [y0 - height, y0] at height z_mm, `mm_per_px`
// per pixel, resampled bilinearly from `photo` (as taken, distorted) through `camera` at `pose`.
PlaneView view_plane(const cv::Mat& photo, const CameraModel& camera, const TablePose& pose, cv::Point2d origin_mm,
                     cv::Size2d size_mm, double mm_per_px, double z_mm);

}  // namespace autoseal::registration

#endif  // AUTOSEAL_REGISTRATION_PLANE_VIEW_H
