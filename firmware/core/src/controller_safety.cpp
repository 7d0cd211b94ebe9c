// The controller's control tick and its safety: e-stop, the link watchdog, following-error and
// stall limits around the path reference and the two axis servos, the underrun count, and the
// stop into HOLD. It is not the motion math itself (motion.cpp) nor the decision that a code is
// done (code_completion.cpp). One class with the other parts (controller.h), split by concern
// into files.
#include "autoseal/core/controller.h"
#include "autoseal/core/fixed_point.h"

namespace autoseal {
namespace core {

ActuatorCommand Controller::control_tick(const SensorSample& in) {
  ++tick_;
  sample_ = in;
  link_.uart_overruns = in.uart_overruns;
  link_.uart_frame_errors = in.uart_frame_errors;
  if (in.estop) {
    enter_fault(FaultCode::kEmergencyStop);
  }
  switch (state_) {
    case ControllerState::kRunning:
    case ControllerState::kStopping:
    case ControllerState::kHold:
      return run_motion();
    case ControllerState::kIdle:
    case ControllerState::kFault:
    case ControllerState::kHoming:
    case ControllerState::kMoving:
    case ControllerState::kJogging:
      break;
  }
  drive_x_ = 0;
  drive_y_ = 0;
  return kMotorsOff;
}

bool Controller::stalled(uint16_t* ticks, int16_t drive, int32_t counts,
                         int32_t* last_counts) const {
  if (!magnitude_exceeds(drive, config_.stall_pwm - 1) || counts != *last_counts) {
    *ticks = 0;
    *last_counts = counts;
    return false;
  }
  if (*ticks < UINT16_MAX) ++*ticks;
  return *ticks >= stall_limit_ticks_;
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
  if (reference_.index() < queue_.done_index() || reference_.index() > queue_.next_index()) {
    enter_fault(FaultCode::kInternal, InternalFault::kReferenceOutsideQueue);
    return kMotorsOff;
  }
  reference_.tick(queue_, available_end, state_ != ControllerState::kRunning, config_);

  const int32_t x = measured_x();
  const int32_t y = measured_y();
  drive_x_ = servo_x_.update(reference_.error_x_q8(x), reference_.velocity_x_q8(), x, config_);
  drive_y_ = servo_y_.update(reference_.error_y_q8(y), reference_.velocity_y_q8(), y, config_);

  const int32_t limit_q8 = config_.following_error_limit_counts * 256;
  if (magnitude_exceeds(servo_x_.error_q8(), limit_q8)) {
    enter_fault(FaultCode::kFollowingErrorX);
  } else if (magnitude_exceeds(servo_y_.error_q8(), limit_q8)) {
    enter_fault(FaultCode::kFollowingErrorY);
  } else if (stalled(&stall_ticks_x_, drive_x_, x, &stall_counts_x_)) {
    enter_fault(FaultCode::kStallX);
  } else if (stalled(&stall_ticks_y_, drive_y_, y, &stall_counts_y_)) {
    enter_fault(FaultCode::kStallY);
  }
  if (state_ == ControllerState::kFault) return kMotorsOff;

  complete_codes();
  if (queue_.done_index() == end_index_) {
    end_job();
    return kMotorsOff;
  }
  if (state_ == ControllerState::kRunning && queue_.empty() &&
      queue_.done_index() > first_index_) {
    if (!in_underrun_) count_saturated(&underruns_);
    in_underrun_ = true;
  } else if (!queue_.empty()) {
    in_underrun_ = false;
  }
  if (state_ == ControllerState::kStopping && !reference_.moving() &&
      !magnitude_exceeds(servo_x_.velocity_q8(), config_.settle_speed_counts * 256) &&
      !magnitude_exceeds(servo_y_.velocity_q8(), config_.settle_speed_counts * 256)) {
    enter_state(ControllerState::kHold);
  }
  const bool valve = state_ != ControllerState::kHold && reference_.moving();
  const ActuatorCommand out = {drive_x_, drive_y_, valve, false, kMotorsOff.armed_limits};
  return out;
}

}  // namespace core
}  // namespace autoseal
