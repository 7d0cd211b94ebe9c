// The controller's control tick and its safety: e-stop, the hard limits (the board's interrupt
// trips and the core's own check every tick), the operator buttons, the link watchdog,
// following-error and stall limits around the path reference and the two axis servos, the job's
// soft limit, the underrun count, and the stop into HOLD. It is not the motion math itself
// (motion.cpp, travel_move.cpp), the travel moves (controller_moves.cpp, controller_homing.cpp)
// nor the decision that a code is done (code_completion.cpp). One class with the other parts
// (controller.h), split by concern into files.
#include "autoseal/core/controller.h"
#include "autoseal/core/fixed_point.h"

namespace autoseal {
namespace core {

namespace {

// The limit switches a motion with these signs drives toward.
__attribute__((noinline)) uint8_t toward_mask(int32_t vx, int32_t vy) {
  const uint8_t x = vx < 0 ? limit_switch_bit(LimitSwitchId::kXMin)
                           : (vx > 0 ? limit_switch_bit(LimitSwitchId::kXMax) : uint8_t{0});
  const uint8_t y = vy < 0 ? limit_switch_bit(LimitSwitchId::kYMin)
                           : (vy > 0 ? limit_switch_bit(LimitSwitchId::kYMax) : uint8_t{0});
  return static_cast<uint8_t>(x | y);
}

uint8_t lowest_switch(uint8_t bits) {
  uint8_t id = 0;
  while (id < 3 && (bits & (1u << id)) == 0) ++id;
  return id;
}

}  // namespace

ActuatorCommand Controller::control_tick(const SensorSample& in) {
  ++tick_;
  sample_ = in;
  link_.uart_overruns = in.uart_overruns;
  link_.uart_frame_errors = in.uart_frame_errors;
  valve_open_ = false;
  debounce_buttons(in.buttons);
  if (in.estop) {
    enter_fault(FaultCode::kEmergencyStop);
  }
  check_limits(in);
  set_nozzle(in_job());
  switch (state_) {
    case ControllerState::kRunning:
    case ControllerState::kStopping:
    case ControllerState::kHold:
      return run_motion();
    case ControllerState::kHoming:
    case ControllerState::kMoving:
    case ControllerState::kJogging:
      return run_travel();
    case ControllerState::kIdle:
    case ControllerState::kFault:
      break;
  }
  drive_x_ = 0;
  drive_y_ = 0;
  return output(false);
}

// Out of line: one copy of each 32-bit difference for the core's many calls.
__attribute__((noinline)) int32_t Controller::measured_x() const {
  return sample_.encoder_x - origin_x_;
}
__attribute__((noinline)) int32_t Controller::measured_y() const {
  return sample_.encoder_y - origin_y_;
}

ActuatorCommand Controller::output(bool valve) const {
  if (state_ == ControllerState::kIdle || state_ == ControllerState::kFault) {
    ActuatorCommand off = kMotorsOff;
    off.nozzle_down = nozzle_down_;
    off.armed_limits = armed_limits_;
    return off;
  }
  const ActuatorCommand out = {drive_x_, drive_y_, valve, nozzle_down_, armed_limits_};
  return out;
}

__attribute__((noinline)) bool Controller::inside_travel(int32_t x, int32_t y, bool steps) const {
  const int32_t max_x = steps ? units_.travel_x_steps : units_.travel_x_counts;
  const int32_t max_y = steps ? units_.travel_y_steps : units_.travel_y_counts;
  return x >= 0 && x <= max_x && y >= 0 && y <= max_y;
}

bool Controller::toward_pressed_switch(int32_t dx, int32_t dy) const {
  return (sample_.switches & toward_mask(dx, dy)) != 0;
}

void Controller::check_limits(const SensorSample& in) {
  // A travel move that started on a pressed switch, away from it, leaves it unarmed until it
  // releases (the servo's jitter at rest must not trip it) or the reference turns toward it.
  uint8_t guard = 0;
  if (in_travel()) {
    guard = static_cast<uint8_t>(limit_guard_ & in.switches &
                                 ~toward_mask(travel_.velocity_x_q8(), travel_.velocity_y_q8()));
  }
  limit_guard_ = guard;
  uint8_t armed = static_cast<uint8_t>(kMotorsOff.armed_limits & ~guard);
  if (state_ == ControllerState::kHoming) {
    // The min switch of the axis being homed is what homing looks for.
    armed = static_cast<uint8_t>(
        armed & ~limit_switch_bit(homing_axis_ == 0 ? LimitSwitchId::kXMin : LimitSwitchId::kYMin));
  }
  // Trips: the board's interrupt cut the motors, or an armed switch reads pressed while its
  // axis was driven toward it last period.
  const uint8_t trips = static_cast<uint8_t>(
      (in.limit_trips | (in.switches & armed & toward_mask(drive_x_, drive_y_))) & 0x0F);
  armed_limits_ = armed;
  if (trips == 0) return;
  homed_axes_ = 0;  // the carriage went where no legal move goes: its position is not trusted
  status_pending_ = true;
  enter_fault(FaultCode::kLimit, InternalFault::kNone, lowest_switch(trips));
}

void Controller::debounce_buttons(uint8_t raw) {
  raw = static_cast<uint8_t>(raw & (kButtonCycleStart | kButtonFeedHold | kButtonAbort));
  if (raw != buttons_raw_) {
    buttons_raw_ = raw;
    buttons_change_tick_ = tick_;
    return;
  }
  if (raw == buttons_ || tick_ - buttons_change_tick_ < config_.button_debounce_ms) return;
  const uint8_t pressed = static_cast<uint8_t>(raw & ~buttons_);
  buttons_ = raw;
  status_pending_ = true;
  // As sealsend's keys: abort, feed hold (PAUSE), cycle start (RESUME).
  if ((pressed & kButtonAbort) != 0) {
    abort(JobEnd::kOperatorAbort);
    return;
  }
  if ((pressed & kButtonFeedHold) != 0) pause(HoldReason::kOperator);
  if ((pressed & kButtonCycleStart) != 0 && state_ != ControllerState::kRunning) resume();
}

bool Controller::stalled(uint16_t* ticks, int16_t drive, int32_t counts,
                         int32_t* last_counts) const {
  if (!magnitude_exceeds(drive, config_.stall_pwm - 1) || counts != *last_counts) {
    *ticks = 0;
    *last_counts = counts;
    return false;
  }
  if (*ticks < UINT16_MAX) ++*ticks;
  return *ticks >= config_.stall_ms;  // ms are ticks (controller_config.h)
}

// Both servos and their stall watch from rest at (x, y), in the frame the caller's positions use.
__attribute__((noinline)) void Controller::reset_servos(int32_t x, int32_t y) {
  servo_x_.reset(x);
  servo_y_.reset(y);
  stall_ticks_x_ = 0;
  stall_ticks_y_ = 0;
  stall_counts_x_ = x;
  stall_counts_y_ = y;
}

// Following error and stall of both servos: the fault one of them trips, or kNone.
FaultCode Controller::servo_fault(int32_t x, int32_t y) {
  const int32_t limit_q8 = config_.following_error_limit_counts * 256;
  if (magnitude_exceeds(servo_x_.error_q8(), limit_q8)) return FaultCode::kFollowingErrorX;
  if (magnitude_exceeds(servo_y_.error_q8(), limit_q8)) return FaultCode::kFollowingErrorY;
  if (stalled(&stall_ticks_x_, drive_x_, x, &stall_counts_x_)) return FaultCode::kStallX;
  if (stalled(&stall_ticks_y_, drive_y_, y, &stall_counts_y_)) return FaultCode::kStallY;
  return FaultCode::kNone;
}

// False (and the fault entered) when a servo limit trips or the state is FAULT.
__attribute__((noinline)) bool Controller::check_servo_limits(int32_t x, int32_t y) {
  const FaultCode fault = servo_fault(x, y);
  if (fault != FaultCode::kNone) enter_fault(fault);
  return state_ != ControllerState::kFault;
}

uint32_t Controller::soft_limit_end(uint32_t available_end) {
  // Each code is checked once, when it comes within reach of the reference: its target lattice
  // point must lie in [0, travel steps] on both axes.
  while (limit_checked_index_ < available_end && soft_limit_index_ == UINT32_MAX) {
    const StepDelta d = step_delta(queue_.at(limit_checked_index_));
    const LatticePoint p = {limit_checked_point_.x + d.dx, limit_checked_point_.y + d.dy};
    if (!inside_travel(p.x, p.y, true)) {
      soft_limit_index_ = limit_checked_index_;
      break;
    }
    limit_checked_point_ = p;
    ++limit_checked_index_;
  }
  return available_end < soft_limit_index_ ? available_end : soft_limit_index_;
}

ActuatorCommand Controller::run_motion() {
  if (state_ == ControllerState::kRunning &&
      tick_ - last_rx_tick_ >= link_timeout_ticks_) {
    hold_reason_ = HoldReason::kLinkLost;
    enter_state(ControllerState::kStopping);
  }
  const uint8_t ahead = config_.blend ? config_.max_codes_ahead : 1;
  uint32_t available_end = queue_.done_index() + ahead;
  if (available_end > queue_.next_index()) available_end = queue_.next_index();
  available_end = soft_limit_end(available_end);
  if (reference_.index() < queue_.done_index() || reference_.index() > queue_.next_index()) {
    enter_fault(FaultCode::kInternal, InternalFault::kReferenceOutsideQueue);
    return output(false);
  }
  // The nozzle goes down at START: the reference waits until it has settled.
  if (nozzle_settled()) {
    reference_.tick(queue_, available_end, state_ != ControllerState::kRunning, config_);
  }

  const int32_t x = measured_x();
  const int32_t y = measured_y();
  drive_x_ = servo_x_.update(reference_.error_x_q8(x), reference_.velocity_x_q8(), x, config_);
  drive_y_ = servo_y_.update(reference_.error_y_q8(y), reference_.velocity_y_q8(), y, config_);
  if (!check_servo_limits(x, y)) return output(false);

  complete_codes();
  if (state_ == ControllerState::kFault) return output(false);
  if (queue_.done_index() == end_index_) {
    job_end_ = JobEnd::kCompleted;
    end_job();
    return output(false);
  }
  const int32_t settle_q8 = config_.settle_speed_counts * 256;
  const bool at_rest = !reference_.moving() &&
                       !magnitude_exceeds(servo_x_.velocity_q8(), settle_q8) &&
                       !magnitude_exceeds(servo_y_.velocity_q8(), settle_q8);
  if (queue_.done_index() == soft_limit_index_ && at_rest) {
    // Stopped on the last lattice point inside the travel; the next code would leave it.
    enter_fault(FaultCode::kSoftLimit);
    return output(false);
  }
  if (state_ == ControllerState::kRunning && queue_.empty() &&
      queue_.done_index() > first_index_) {
    if (!in_underrun_) count_saturated(&underruns_);
    in_underrun_ = true;
  } else if (!queue_.empty()) {
    in_underrun_ = false;
  }
  if (state_ == ControllerState::kStopping && at_rest) {
    enter_state(ControllerState::kHold);
  }
  const bool valve = valve_open_for(state_ == ControllerState::kRunning, reference_);
  valve_open_ = valve;
  return output(valve);
}

}  // namespace core
}  // namespace autoseal
