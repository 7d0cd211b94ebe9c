#include "autoseal/vision/field_frame.h"

#include <cmath>
#include <sstream>

#include "autoseal/vision/vision_error.h"

namespace autoseal::vision {

FieldFrame field_frame_for(cv::Size image, FieldSize field) {
  auto bad = [](const std::string& message) { throw VisionError(VisionErrorKind::kBadOption, message); };
  if (!std::isfinite(field.width_mm) || !std::isfinite(field.height_mm) || field.width_mm < 10.0 ||
      field.height_mm < 10.0 || field.width_mm > 10000.0 || field.height_mm > 10000.0) {
    bad("--field must be between 10 and 10000 mm on each side");
  }
  if (image.width <= 0 || image.height <= 0) {
    bad("empty image");
  }
  const double rx = field.width_mm / image.width;
  const double ry = field.height_mm / image.height;
  if (std::abs(rx - ry) > 0.02 * rx) {
    std::ostringstream message;
    message << "--field " << field.width_mm << "x" << field.height_mm << " mm does not match the photo's "
            << image.width << "x" << image.height << " px aspect (" << rx << " vs " << ry
            << " mm/px); give the field the photo really covers";
    bad(message.str());
  }
  return FieldFrame{rx};
}

}  // namespace autoseal::vision
