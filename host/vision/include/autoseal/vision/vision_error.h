// The ways the vision pipeline refuses a photo or an option; sealpath maps each to its exit code.
#ifndef AUTOSEAL_VISION_VISION_ERROR_H
#define AUTOSEAL_VISION_VISION_ERROR_H

#include <stdexcept>
#include <string>

namespace autoseal::vision {

enum class VisionErrorKind {
  kBadOption,        // an absurd --field/--step/--inset/--canny value, or one that does not fit the photo
  kUnreadableInput,  // missing, empty, truncated, not an image
  kNoPart,           // nothing that looks like a part on the background
  kPartTouchesEdge,  // the part is cut by the frame edge
  kAmbiguousParts,   // two parts of similar size
};

class VisionError : public std::runtime_error {
 public:
  VisionError(VisionErrorKind kind, const std::string& message) : std::runtime_error(message), kind_(kind) {}
  VisionErrorKind kind() const noexcept { return kind_; }

 private:
  VisionErrorKind kind_;
};

const char* to_string(VisionErrorKind kind);

}  // namespace autoseal::vision

#endif  // AUTOSEAL_VISION_VISION_ERROR_H
