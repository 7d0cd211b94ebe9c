// The field mat as a picture to print (sealcal mat) or to render into synthetic photos (the tests):
// FieldMat drawn at a given resolution, every edge at its exact place (pixels partly covered are
// shaded by the covered area, so a marker's corner lies where marker_corners() says to a fraction
// of a pixel at any scale).
#ifndef AUTOSEAL_REGISTRATION_FIELD_MAT_DRAWING_H
#define AUTOSEAL_REGISTRATION_FIELD_MAT_DRAWING_H

#include <vector>

#include <opencv2/core.hpp>

namespace autoseal::registration {

// A printable sheet as axis-aligned shapes in page millimetres (origin at the sheet's top-left
// corner, x right, y down, as a printer sees it), painted in order over a background: what the PNG
// (rasterize) and the PDF (vector shapes) are both drawn from.
struct PrintShape {
  double x = 0, y = 0, width = 0, height = 0;  // mm
  cv::Mat levels;  // CV_8UC1, rows x cols equal cells over the rectangle (row 0 at its top); 1 x 1 = plain
};
struct PrintLayout {
  double width = 0, height = 0;  // mm
  unsigned char background = 255;
  std::vector<PrintShape> shapes;
};

// The layout drawn at `px_per_mm`: round(width * px_per_mm) x round(height * px_per_mm), CV_8UC1; a
// pixel partly covered by a shape is the area-weighted mean of what covers it.
cv::Mat rasterize(const PrintLayout& layout, double px_per_mm);

// The field mat as a layout: 500 x 400 mm, page (0, 0) at the field's (-50, +50).
PrintLayout field_mat_layout();

struct FieldMatDrawing {
  // Grey levels (CV_8UC1): the dark background, the light field border, the markers' white squares
  // and black cells.
  static constexpr unsigned char kBackground = 32;
  static constexpr unsigned char kBorderLine = 200;
  static constexpr unsigned char kWhite = 255;
  static constexpr unsigned char kBlack = 0;
  // The field's border: a light line this wide, centred on the field's edge (x = 0, 400; y = 0, -300).
  static constexpr double kBorderLineWidth = 1.0;  // mm
  // The resolutions draw_field_mat accepts, pixels per mm (about 25 to 1000 DPI).
  static constexpr double kMinPxPerMm = 1.0;
  static constexpr double kMaxPxPerMm = 40.0;
};

// The mat's image size at `px_per_mm`: round(500 * px_per_mm) x round(400 * px_per_mm).
cv::Size field_mat_image_size(double px_per_mm);

// Where the field-frame point (x, y) mm lies in the mat's image, in OpenCV's pixel convention (pixel
// (c, r)'s centre at (c, r)): the mat's top-left corner (field x = -50, y = +50) is the top-left
// corner of pixel (0, 0), i.e. (-0.5, -0.5); columns grow toward +X, rows toward -Y.
//   u = (x - FieldMat::kMinX) * px_per_mm - 0.5,  v = (FieldMat::kMaxY - y) * px_per_mm - 0.5
cv::Point2d field_to_mat_pixel(cv::Point2d field_mm, double px_per_mm);

// The whole 500 x 400 mm mat (field_mat_layout rasterized) at `px_per_mm` (in [kMinPxPerMm, kMaxPxPerMm], else
// std::invalid_argument): CV_8UC1, field_mat_image_size(px_per_mm); dark background, the field's
// border as a thin light line, the four DICT_4X4_50 markers upright (top toward +Y) on their white
// squares, at FieldMat's centres.
cv::Mat draw_field_mat(double px_per_mm);

}  // namespace autoseal::registration

#endif  // AUTOSEAL_REGISTRATION_FIELD_MAT_DRAWING_H
