#include "sign_on_reset.h"

namespace autoseal::sim {

namespace {

// A burst that stops for this long before a whole frame has come is not a sign-on.
constexpr double kBurstPauseS = 0.02;

}  // namespace

bool SignOnReset::is_sign_on(const std::vector<uint8_t>& b) {
  // STK500v2 (Atmel AVR068): MESSAGE_START, sequence, size (big-endian, 1), TOKEN, CMD_SIGN_ON,
  // then the XOR of every byte before it.
  if (b.size() < kSignOnBytes) return false;
  if (b[0] != 0x1B || b[2] != 0x00 || b[3] != 0x01 || b[4] != 0x0E || b[5] != 0x01) return false;
  uint8_t x = 0;
  for (size_t i = 0; i + 1 < kSignOnBytes; ++i) x = static_cast<uint8_t>(x ^ b[i]);
  return x == b[kSignOnBytes - 1];
}

std::vector<uint8_t> SignOnReset::filter(const std::vector<uint8_t>& in, double wall_dt, bool* reset) {
  *reset = false;
  std::vector<uint8_t> out;
  out.swap(after_reset_);
  if (!modelled_) {
    out.insert(out.end(), in.begin(), in.end());
    return out;
  }
  if (in.empty()) {
    quiet_s_ += wall_dt;
    if (holding_ && quiet_s_ >= kBurstPauseS) {  // a short burst: not a sign-on
      holding_ = false;
      out.insert(out.end(), held_.begin(), held_.end());
      held_.clear();
    }
    return out;
  }
  if (!holding_ && quiet_s_ + wall_dt >= kQuietLineS) holding_ = true;
  quiet_s_ = 0;
  if (!holding_) {
    out.insert(out.end(), in.begin(), in.end());
    return out;
  }
  held_.insert(held_.end(), in.begin(), in.end());
  if (held_.size() < kSignOnBytes) return out;
  holding_ = false;
  if (is_sign_on(held_)) {
    *reset = true;
    ++resets_;
    after_reset_.swap(held_);
  } else {
    out.insert(out.end(), held_.begin(), held_.end());
  }
  held_.clear();
  return out;
}

}  // namespace autoseal::sim
