#include "autoseal/core/code_queue.h"

namespace autoseal {
namespace core {

namespace {
constexpr uint16_t kSlotMask = CodeQueue::kCapacity - 1;
constexpr uint16_t kByteMask = CodeQueue::kCapacity / 2 - 1;

// The code at `index` of a packed array (two a byte, the earlier in the high nibble).
uint8_t code_value(const uint8_t* packed, uint16_t index) {
  const uint8_t byte = packed[index >> 1];
  return (index & 1u) ? static_cast<uint8_t>(byte & 0x0F) : static_cast<uint8_t>(byte >> 4);
}

}  // namespace

__attribute__((noinline)) void CodeQueue::reset(uint32_t first_index) {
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
  uint16_t source = first;
  uint16_t left = n;
  if (left != 0 && (next_ & 1u) != 0) {  // a half-filled byte first: then whole bytes
    push(direction_code_from_value(code_value(packed, source)));
    ++source;
    --left;
  }
  // Whole target bytes: a copy when the nibbles line up, else each from two source nibbles.
  // The byte index wraps by its own mask, so the loop has no per-code branches.
  uint16_t at = static_cast<uint16_t>((next_ & kSlotMask) >> 1);
  const uint8_t* from = packed + (source >> 1);
  const uint16_t bytes = static_cast<uint16_t>(left >> 1);
  if ((source & 1u) == 0) {
    for (uint16_t i = 0; i < bytes; ++i) {
      packed_[at] = from[i];
      at = static_cast<uint16_t>((at + 1) & kByteMask);
    }
  } else {
    for (uint16_t i = 0; i < bytes; ++i) {
      packed_[at] = static_cast<uint8_t>((from[i] << 4) | (from[i + 1] >> 4));
      at = static_cast<uint16_t>((at + 1) & kByteMask);
    }
  }
  next_ += static_cast<uint16_t>(bytes << 1);
  source = static_cast<uint16_t>(source + (bytes << 1));
  if ((left & 1u) != 0) {
    push(direction_code_from_value(code_value(packed, source)));
  }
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
