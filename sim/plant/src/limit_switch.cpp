#include "autoseal/sim/limit_switch.h"

namespace autoseal::sim {

namespace {

// While it bounces, the contact changes state after a gap drawn from this range.
constexpr double kMinToggleGapS = 0.05e-3;
constexpr double kMaxToggleGapS = 0.5e-3;

}  // namespace

uint64_t SwitchNoise::next() {
  state_ += 0x9E3779B97F4A7C15ull;
  uint64_t z = state_;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

double SwitchNoise::uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }

SwitchContact::SwitchContact(Side side, double trip_mm, bool fitted, const SwitchParams& params,
                             SwitchFault fault, uint64_t seed, double position_mm)
    : side_(side), trip_mm_(trip_mm), fitted_(fitted), params_(params), fault_(fault),
      noise_(seed) {
  approach_mm_ = trip_mm_ + params_.repeatability_mm * (2.0 * noise_.uniform() - 1.0);
  const double depth = side_ == Side::kMin ? approach_mm_ - position_mm : position_mm - approach_mm_;
  pressed_ = fitted_ && depth >= 0;
  target_level_ = level_ = settled_level();
}

void SwitchContact::update(double position_mm, double time_s) {
  if (fitted_) {
    // How far the carriage is past this approach's trip point, toward the end it guards.
    const double depth =
        side_ == Side::kMin ? approach_mm_ - position_mm : position_mm - approach_mm_;
    if (!pressed_ && depth >= 0) {
      pressed_ = true;
    } else if (pressed_ && depth < -params_.hysteresis_mm) {
      pressed_ = false;
      approach_mm_ = trip_mm_ + params_.repeatability_mm * (2.0 * noise_.uniform() - 1.0);
    }
  }
  follow_settled(time_s);
}

void SwitchContact::set_fault(SwitchFault fault, double time_s) {
  fault_ = fault;
  follow_settled(time_s);
}

bool SwitchContact::settled_level() const {
  switch (fault_) {
    case SwitchFault::kNone: return pressed_;
    case SwitchFault::kNeverTriggers: return false;
    case SwitchFault::kStuckPressed:
    case SwitchFault::kBrokenWire: return true;
  }
  return true;
}

double SwitchContact::next_toggle_gap_s() {
  return kMinToggleGapS + (kMaxToggleGapS - kMinToggleGapS) * noise_.uniform();
}

void SwitchContact::follow_settled(double time_s) {
  const bool settled = settled_level();
  if (settled != target_level_) {
    target_level_ = settled;
    level_ = settled;  // the first touch or break of the contact
    bouncing_ = params_.bounce_ms > 0;
    bounce_end_s_ = time_s + params_.bounce_ms * 1e-3;
    next_toggle_s_ = time_s + next_toggle_gap_s();
  }
  if (!bouncing_) return;
  while (next_toggle_s_ <= time_s && next_toggle_s_ < bounce_end_s_) {
    level_ = !level_;
    next_toggle_s_ += next_toggle_gap_s();
  }
  if (time_s >= bounce_end_s_) {
    bouncing_ = false;
    level_ = target_level_;
  }
}

}  // namespace autoseal::sim
