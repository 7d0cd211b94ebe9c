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

uint16_t CodeQueue::push_packed(const uint8_t* packed, uint16_t first, uint16_t count) {
  const uint16_t n = count < free_space() ? count : free_space();
  uint16_t slot = static_cast<uint16_t>(next_ & kSlotMask);
  uint16_t source = first;
  uint16_t left = n;
  while (left != 0) {
    if ((source & 1u) == 0 && (slot & 1u) == 0 && left >= 2) {
      packed_[slot >> 1] = packed[source >> 1];
      source = static_cast<uint16_t>(source + 2);
      slot = static_cast<uint16_t>((slot + 2) & kSlotMask);
      left = static_cast<uint16_t>(left - 2);
      continue;
    }
    const uint8_t byte = packed[source >> 1];
    const uint8_t value = (source & 1u) ? static_cast<uint8_t>(byte & 0x0F)
                                        : static_cast<uint8_t>(byte >> 4);
    uint8_t& target = packed_[slot >> 1];
    target = (slot & 1u) ? static_cast<uint8_t>((target & 0xF0) | value)
                         : static_cast<uint8_t>((target & 0x0F) | (value << 4));
    source = static_cast<uint16_t>(source + 1);
    slot = static_cast<uint16_t>((slot + 1) & kSlotMask);
    left = static_cast<uint16_t>(left - 1);
  }
  next_ += n;
  return n;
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
