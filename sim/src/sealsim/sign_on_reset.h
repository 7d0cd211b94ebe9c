// The Mega's reset as avrdude gives it: avrdude pulses DTR, which reaches RESET through a
// capacitor, then sends an STK500v2 sign-on to the bootloader the pulse started. A pty carries
// no DTR, so sealsim --bootloader takes the sign-on itself as the sign of the pulse: when the
// first bytes after a quiet line are an STK500v2 sign-on frame, the board resets and then gets
// them, as the bootloader would after the pulse. Anything else passes through untouched, and the
// quiet line keeps a sign-on's bytes inside a job's stream from ever resetting the board.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace autoseal::sim {

class SignOnReset {
 public:
  static constexpr double kQuietLineS = 0.25;  // of wall time without a byte from the host
  static constexpr size_t kSignOnBytes = 7;    // 1B seq 00 01 0E 01 checksum

  explicit SignOnReset(bool modelled) : modelled_(modelled) {}

  // The host's bytes of this loop (`in`, after `wall_dt` s of wall time since the last call) in,
  // the bytes for the controller now out. *reset: the board resets now, before these bytes. The
  // first bytes after a quiet line are held until they are a whole frame or the host pauses; a
  // sign-on reaches the reset board one call later, once its bootloader listens.
  std::vector<uint8_t> filter(const std::vector<uint8_t>& in, double wall_dt, bool* reset);
  uint32_t resets() const { return resets_; }

  // True when `b` starts with an STK500v2 CMD_SIGN_ON message with a good checksum.
  static bool is_sign_on(const std::vector<uint8_t>& b);

 private:
  bool modelled_;
  double quiet_s_ = kQuietLineS;  // the line is quiet at start
  bool holding_ = false;
  std::vector<uint8_t> held_;
  std::vector<uint8_t> after_reset_;  // a sign-on, for the next call
  uint32_t resets_ = 0;
};

}  // namespace autoseal::sim
