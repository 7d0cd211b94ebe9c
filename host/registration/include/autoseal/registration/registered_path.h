// sealpath with registration: a photo of a part on the field mat, through a calibrated camera, to
// the path along the part's top face in field mm (and, with the mat's place on the machine, in
// machine mm on the machine's step lattice). The stages: the mat's markers and the table's pose
// for this photo (never cached: the camera may have been bumped), the square-on view of the plane
// z = H, the top face isolated in it from the darker side walls and the mat's light marks, then
// field mode's outline finder and path stages on that view.
#ifndef AUTOSEAL_REGISTRATION_REGISTERED_PATH_H
#define AUTOSEAL_REGISTRATION_REGISTERED_PATH_H

#include <optional>
#include <vector>

#include <opencv2/core.hpp>

#include "autoseal/registration/camera_model.h"
#include "autoseal/registration/machine_placement.h"
#include "autoseal/registration/plane_view.h"
#include "autoseal/registration/table_pose.h"
#include "autoseal/vision/pipeline.h"

namespace autoseal::registration {

struct RegisteredOptions {
  vision::SealpathOptions path;   // step, inset, direction, canny; its field is the mat's field
  double part_height_mm = 0.0;    // --part-height: the top face's height above the table
};

struct RegisteredResult {
  MatSighting sighting;
  PoseFit fit;
  double view_mm_per_px = 0.0;     // the top-face view's scale
  // Field mode's result on the view: outline_mm is the top outline in the field frame (z = H);
  // without a placement its lattice and codes are the path, anchored at the field's origin.
  vision::SealpathResult field;
  // With a placement: the outline in machine mm and the path on the machine's lattice (anchored at
  // machine zero); `machine`'s outline_mm, lattice and start_mm are all in machine mm.
  std::optional<MachinePlacement> placement;
  vision::SealpathResult machine;
  // The path's start in the field frame (for the codes file's start_mm) and in the photo.
  cv::Point2d start_field_mm;
  cv::Point2d start_photo_px;
};

// The top face in the view of the plane z = H: the largest light region that survives an opening
// wider than the mat's printed marks and does not touch the view's edge (the table beyond the mat,
// seen in a tall part's plane; unless nothing larger than a printed mark is left), found on a
// 0.5 mm/px copy of a finer view; then, at the view's own scale, only what is as light as that face
// near it (the side walls are darker), without the stubs of printed lines touching it.
struct TopFace {
  cv::Mat face;   // the view with everything but the top face at the mat's dark level: where the part is found
  cv::Mat edges;  // the view with the mat's light marks off the face at that level: where its edge is measured
};

// Throws VisionError(kNoPart) if nothing light is there.
TopFace isolate_top_face(const cv::Mat& view_grey, double mm_per_px);

// Throws RegistrationError (markers, pose, size, height), VisionError (no part, part touches the
// field's edge, ambiguous, bad option).
RegisteredResult run_registered_sealpath(const cv::Mat& photo, const CameraModel& camera,
                                         const RegisteredOptions& options,
                                         const std::optional<MachinePlacement>& placement);

}  // namespace autoseal::registration

#endif  // AUTOSEAL_REGISTRATION_REGISTERED_PATH_H
