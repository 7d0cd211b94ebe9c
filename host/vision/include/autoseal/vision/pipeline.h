// The whole sealpath pipeline: grey photo -> outline -> (inset) -> step lattice -> direction codes.
#ifndef AUTOSEAL_VISION_PIPELINE_H
#define AUTOSEAL_VISION_PIPELINE_H

#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "autoseal/codes_file.h"
#include "autoseal/direction_code.h"
#include "autoseal/vision/edges.h"
#include "autoseal/vision/field_frame.h"
#include "autoseal/vision/lattice.h"

namespace autoseal::vision {

enum class Method { kContour, kPaper };

const char* to_string(Method method);

struct SealpathOptions {
  FieldSize field;                         // --field WxH, mm covered by the photo
  double step_mm = 1.25;                   // --step, lattice step (90 degrees on a 5 mm lead)
  Method method = Method::kContour;        // --method
  std::optional<CannyThresholds> canny;    // --canny LOW,HIGH; automatic when empty
  double inset_mm = 0.0;                   // --inset
  PathDirection direction = PathDirection::kClockwise;  // --direction
};

struct SealpathResult {
  Method method = Method::kContour;
  cv::Size image_size;
  double mm_per_px = 0.0;
  double step_mm = 0.0;
  int working_scale = 1;            // the contour method detects on the photo shrunk by this factor
  int closing_radius = 0;           // working px; gaps up to twice this were bridged
  CannyThresholds canny;            // thresholds used (on the working image)
  std::vector<cv::Point2d> outline_px;  // detected outer boundary, full-resolution pixels
  std::vector<cv::Point2d> outline_mm;  // the same in the field frame
  std::vector<cv::Point2d> bead_mm;     // what was resampled: outline_mm moved in by inset_mm
  std::vector<LatticePoint> lattice;    // the path, starting at its start point, oriented, closed
  std::vector<DirectionCode> codes;     // lattice.size() codes, the last one returns to the start
  cv::Point2d start_mm;
  cv::Point2d start_px;
  PathDirection direction = PathDirection::kClockwise;
  double inset_mm = 0.0;
  double length_mm = 0.0;
};

// Throws VisionError(kBadOption) for absurd options (step outside [0.05, 50] mm, inset outside
// [0, 500] mm or not smaller than half the field, Canny thresholds not 0 < low <= high <= 10000).
void validate_options(const SealpathOptions& options);

// Runs every stage on a CV_8UC1 photo. Throws VisionError (kBadOption, kNoPart, kPartTouchesEdge,
// kAmbiguousParts). With `edge_grey` (the contour method only; same size and type), the part is
// found in `grey` and its outline refined, and its blur measured, in `edge_grey`: a picture of the
// part alone to find it in, and the same scene with the part's edge as the camera saw it.
SealpathResult run_sealpath(const cv::Mat& grey, const SealpathOptions& options, const cv::Mat& edge_grey = cv::Mat());

// The stages after the outline, on an outline in mm of the frame the lattice is anchored in (the
// field's in field mode, the machine's with registration and --machine): the inset (flattened to
// a fraction of `resolution_mm`, the outline's own precision), the step lattice, its orientation
// and the codes. Fills bead_mm, lattice, codes, start_mm and length_mm of `result`. Throws
// VisionError(kNoPart) for an outline smaller than a few steps.
void plan_path(const std::vector<cv::Point2d>& outline_mm, const SealpathOptions& options, double resolution_mm,
               SealpathResult& result);

// The codes file sealpath writes for `result` (header + codes).
CodesFile codes_file_for(const SealpathResult& result, const std::string& source);

}  // namespace autoseal::vision

#endif  // AUTOSEAL_VISION_PIPELINE_H
