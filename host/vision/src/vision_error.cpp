#include "autoseal/vision/vision_error.h"

namespace autoseal::vision {

const char* to_string(VisionErrorKind kind) {
  switch (kind) {
    case VisionErrorKind::kBadOption:
      return "bad option";
    case VisionErrorKind::kUnreadableInput:
      return "unreadable input";
    case VisionErrorKind::kNoPart:
      return "no part found";
    case VisionErrorKind::kPartTouchesEdge:
      return "part touches the frame edge";
    case VisionErrorKind::kAmbiguousParts:
      return "ambiguous parts";
  }
  return "unknown";
}

}  // namespace autoseal::vision
