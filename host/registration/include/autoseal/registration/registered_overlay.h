// The overlay of a registered sealpath run, drawn on the photo as taken: the mat's markers with
// their ids and fit residuals (found corners, and where the fitted pose puts them), the top face's
// outline and the robot's path projected back into the photo through the camera at z = H, the
// start, and a legend with the pose (the camera's height and tilt) and the fits' RMS.
#ifndef AUTOSEAL_REGISTRATION_REGISTERED_OVERLAY_H
#define AUTOSEAL_REGISTRATION_REGISTERED_OVERLAY_H

#include <string>

#include <opencv2/core.hpp>

#include "autoseal/registration/camera_model.h"
#include "autoseal/registration/registered_path.h"
#include "autoseal/vision/overlay.h"

namespace autoseal::registration {

// The robot's path (result.machine's lattice with a placement, else result.field's) as field-frame
// points at the top face's height, in path order.
std::vector<cv::Point3d> path_points_in_field(const RegisteredResult& result, double part_height_mm);

// The mat's markers on an overlay: the corners as found, where the fitted pose puts them, the id and
// each marker's residual.
void draw_mat_markers(vision::OverlayCanvas& canvas, const CameraModel& camera, const MatSighting& sighting,
                      const PoseFit& fit);

// What `sealcal check` draws: the markers, the mat's and the field's outlines on the table (z = 0) as
// the fitted pose sees them, and a legend with the camera's height, tilt and the fit's RMS.
cv::Mat render_mat_check(const cv::Mat& photo, const CameraModel& camera, const MatSighting& sighting,
                         const PoseFit& fit, const std::string& source, int max_width = 1600);

cv::Mat render_registered_overlay(const cv::Mat& photo, const CameraModel& camera, const RegisteredResult& result,
                                  double part_height_mm, const std::string& source, int max_width = 1600);

}  // namespace autoseal::registration

#endif  // AUTOSEAL_REGISTRATION_REGISTERED_OVERLAY_H
