#include "autoseal/registration/field_mat.h"

#include <opencv2/aruco.hpp>

namespace autoseal::registration {

static_assert(FieldMat::kMarkerSide == 6 * FieldMat::kMarkerCell, "4x4 bits plus a one-cell border");
static_assert(FieldMat::kDictionary == cv::aruco::DICT_4X4_50);

std::array<cv::Point3d, 4> marker_corners(int id) {
  CV_Assert(id >= 0 && id < FieldMat::kMarkerCount);
  const double cx = FieldMat::kMarkerCentre[static_cast<size_t>(id)][0];
  const double cy = FieldMat::kMarkerCentre[static_cast<size_t>(id)][1];
  const double h = FieldMat::kMarkerSide / 2;
  // Y is up in the field frame: the top edge is at cy + h.
  return {cv::Point3d(cx - h, cy + h, 0), cv::Point3d(cx + h, cy + h, 0), cv::Point3d(cx + h, cy - h, 0),
          cv::Point3d(cx - h, cy - h, 0)};
}

}  // namespace autoseal::registration
