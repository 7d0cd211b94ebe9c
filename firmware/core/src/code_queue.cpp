#include "autoseal/core/code_queue.h"

namespace autoseal {
namespace core {

namespace {
constexpr uint16_t kSlotMask = CodeQueue::kCapacity - 1;
}

void CodeQueue::reset(uint32_t first_index) {
  done_ = first_index;
  next_ = first_index;
}

bool CodeQueue::push(DirectionCode code) {
  if (used() >= kCapacity) {
    return false;
  }
  const uint16_t slot = static_cast<uint16_t>(next_ & kSlotMask);
  uint8_t& byte = packed_[slot / 2];
  const uint8_t value = to_value(code);
  byte = (slot % 2 == 0) ? static_cast<uint8_t>((byte & 0x0F) | (value << 4))
                         : static_cast<uint8_t>((byte & 0xF0) | value);
  ++next_;
  return true;
}

DirectionCode CodeQueue::at(uint32_t index) const {
  const uint16_t slot = static_cast<uint16_t>(index & kSlotMask);
  const uint8_t byte = packed_[slot / 2];
  return direction_code_from_value((slot % 2 == 0) ? static_cast<uint8_t>(byte >> 4)
                                                   : static_cast<uint8_t>(byte & 0x0F));
}

bool CodeQueue::pop() {
  if (empty()) {
    return false;
  }
  ++done_;
  return true;
}

}  // namespace core
}  // namespace autoseal
