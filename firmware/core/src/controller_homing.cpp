// HOME: per axis (Y first, then X, when both are asked for), a sequence of travel moves on that
// axis with the other one held: off the min switch if it starts pressed, a fast seek toward it,
// a back-off, a slow second approach whose trip sets machine zero (that count plus the pull-off),
// and the pull-off to zero, where the switch must read released. A switch not found within the
// travel plus the margin (or the carriage stalled against the hard stop during a seek) and a
// switch that does not release are FAULT(HOMING_FAILED) naming the axis, motors off. The min
// switch of the axis being homed is not armed as a hard limit meanwhile (check_limits). One class
// with the other parts (controller.h), split by concern into files.
#include "autoseal/core/controller.h"
#include "autoseal/core/fixed_point.h"

namespace autoseal {
namespace core {

namespace {

enum HomingPhase : uint8_t {
  kOffSwitch = 0,      // started pressed: + at seek speed until it releases
  kSeek = 1,           // - at seek speed until it trips
  kSeekBrake = 2,      // braking after the trip
  kBackOff = 3,        // + by homing_backoff_um
  kApproach = 4,       // - at feed speed until it trips: zero = that count + pull-off
  kApproachBrake = 5,
  kPullOff = 6,        // to zero; the switch must read released there
};

// A switch reads released only after this many ticks in a row (its contact bounces).
constexpr uint8_t kReleaseTicks = 10;

static_assert(static_cast<uint8_t>(HomingFailure::kXNotFound) == 1 &&
                  static_cast<uint8_t>(HomingFailure::kXStuck) == 2 &&
                  static_cast<uint8_t>(HomingFailure::kYNotFound) == 3 &&
                  static_cast<uint8_t>(HomingFailure::kYStuck) == 4,
              "homing_failed() computes the failure from the axis");

}  // namespace

bool Controller::execute_home(const HomeMsg& m, NakReason* reason) {
  *reason = NakReason::kBadState;
  if (state_ != ControllerState::kIdle) return false;
  *reason = NakReason::kBadField;
  const uint8_t axes = static_cast<uint8_t>(m.axes & (kHomeX | kHomeY));
  if (axes == 0) return false;
  homed_axes_ = static_cast<uint8_t>(homed_axes_ & ~axes);
  homing_axes_ = axes;
  begin_travel(ControllerState::kHoming);
  begin_homing_axis();
  return true;
}

void Controller::begin_homing_axis() {
  homing_axis_ = (homing_axes_ & kHomeY) != 0 ? 1 : 0;
  homing_released_ticks_ = 0;
  const LimitSwitchId min_switch = homing_axis_ == 0 ? LimitSwitchId::kXMin : LimitSwitchId::kYMin;
  const int32_t at = homing_axis_ == 0 ? travel_.x() : travel_.y();
  if ((sample_.switches & limit_switch_bit(min_switch)) != 0) {
    homing_phase_ = kOffSwitch;
    start_travel_axis(homing_axis_, at + units_.homing_backoff_counts + units_.homing_pulloff_counts,
                      units_.homing_seek_q8);
  } else {
    homing_phase_ = kSeek;
    const int32_t travel = homing_axis_ == 0 ? units_.travel_x_counts : units_.travel_y_counts;
    start_travel_axis(homing_axis_, at - travel - units_.homing_margin_counts, units_.homing_seek_q8);
  }
}

void Controller::homing_failed(bool stuck) {
  // X not found, X stuck, Y not found, Y stuck: 1 + 2 * axis + stuck (static_asserts above).
  const uint8_t failure = static_cast<uint8_t>(1 + 2 * homing_axis_ + (stuck ? 1 : 0));
  enter_fault(FaultCode::kHomingFailed, InternalFault::kNone, failure);
}

void Controller::homing_tick() {
  const int32_t x = sample_.encoder_x;
  const int32_t y = sample_.encoder_y;
  const bool seeking = homing_phase_ == kSeek || homing_phase_ == kSeekBrake ||
                       homing_phase_ == kApproach || homing_phase_ == kApproachBrake;
  const FaultCode fault = servo_fault(x, y);
  if (fault != FaultCode::kNone) {
    // Blocked while seeking: the hard stop before any switch (a switch that never triggers).
    if (seeking) {
      homing_failed(false);
    } else {
      enter_fault(fault);
    }
    return;
  }
  if (state_ == ControllerState::kFault) return;
  if (travel_link_lost_) {
    if (!travel_.moving() && carriage_settled(x, y, INT32_MAX)) finish_travel();
    return;
  }
  const LimitSwitchId min_switch = homing_axis_ == 0 ? LimitSwitchId::kXMin : LimitSwitchId::kYMin;
  const bool pressed = (sample_.switches & limit_switch_bit(min_switch)) != 0;
  if (pressed) {
    homing_released_ticks_ = 0;
  } else if (homing_released_ticks_ < kReleaseTicks) {
    ++homing_released_ticks_;
  }
  const bool released = homing_released_ticks_ >= kReleaseTicks;
  const int32_t at = homing_axis_ == 0 ? travel_.x() : travel_.y();
  switch (homing_phase_) {
    case kOffSwitch:
      if (travel_stop_) {
        if (!travel_.moving()) begin_homing_axis();  // released and at rest: now seek
      } else if (released) {
        travel_stop_ = true;
      } else if (travel_.arrived()) {
        homing_failed(true);
      }
      return;
    case kSeek:
      if (pressed) {
        travel_stop_ = true;
        homing_phase_ = kSeekBrake;
      } else if (travel_.arrived()) {
        homing_failed(false);
      }
      return;
    case kSeekBrake:
      if (!travel_.moving()) {
        homing_phase_ = kBackOff;
        start_travel_axis(homing_axis_, at + units_.homing_backoff_counts, units_.homing_seek_q8);
      }
      return;
    case kBackOff:
      if (!travel_.arrived()) return;
      if (!released) {
        homing_failed(true);
        return;
      }
      homing_phase_ = kApproach;
      start_travel_axis(homing_axis_, at - 2 * units_.homing_backoff_counts, units_.homing_feed_q8);
      return;
    case kApproach:
      if (pressed) {
        homing_zero_ = (homing_axis_ == 0 ? x : y) + units_.homing_pulloff_counts;
        travel_stop_ = true;
        homing_phase_ = kApproachBrake;
      } else if (travel_.arrived()) {
        homing_failed(false);
      }
      return;
    case kApproachBrake:
      if (!travel_.moving()) {
        homing_phase_ = kPullOff;
        start_travel_axis(homing_axis_, homing_zero_, units_.homing_seek_q8);
      }
      return;
    case kPullOff:
    default:
      if (!travel_.arrived() || !carriage_settled(x, y, config_.tolerance_counts >> 1)) return;
      if (!released) {
        homing_failed(true);
        return;
      }
      {
        const uint8_t axis_bit = homing_axis_ == 0 ? kHomeX : kHomeY;
        *(homing_axis_ == 0 ? &zero_x_ : &zero_y_) = homing_zero_;
        homed_axes_ = static_cast<uint8_t>(homed_axes_ | axis_bit);
        homing_axes_ = static_cast<uint8_t>(homing_axes_ & ~axis_bit);
      }
      status_pending_ = true;
      if (homing_axes_ != 0) {
        begin_homing_axis();
      } else {
        finish_travel();
      }
      return;
  }
}

}  // namespace core
}  // namespace autoseal
