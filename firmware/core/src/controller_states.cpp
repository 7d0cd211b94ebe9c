// The controller's job state machine: boot (and the reset carry that reports the previous
// session), START and its checks (homed, inside the travel, at the start), the commands PAUSE,
// RESUME, ABORT and CLEAR_FAULT (from the host or the operator's buttons), the end of a job, the
// latched fault and the nozzle output. It does not parse frames (controller_endpoint.cpp) or move the carriage
// (controller_safety.cpp); it sets the state those parts read. One class with the other parts
// (controller.h), split by concern into files.
#include "autoseal/core/controller.h"
#include "autoseal/core/fixed_point.h"

#include <string.h>

namespace autoseal {
namespace core {

namespace {

constexpr uint32_t kCarryKey = 0xA5C3E10Fu;
__attribute__((noinline)) uint32_t carry_check(uint32_t session_id, uint32_t done_index) {
  return (session_id ^ kCarryKey) + (done_index * 2654435761u);
}

}  // namespace

void Controller::boot(uint32_t session_id, ResetCause cause) {
  const bool ram_kept = cause != ResetCause::kPowerOn && cause != ResetCause::kBrownOut;
  const ResetCarry carry = *carry_;
  if (ram_kept && carry.session_id != 0 &&
      carry.check == carry_check(carry.session_id, carry.done_index)) {
    previous_session_id_ = carry.session_id;
    previous_done_index_ = carry.done_index;
  } else {
    previous_session_id_ = 0;
    previous_done_index_ = 0;
  }
  session_id_ = session_id == 0 ? 1 : session_id;
  if (session_id_ == previous_session_id_) session_id_ = ~session_id_ | 1u;
  reset_cause_ = cause;
  // Every field's reset value is zero (ResetState); its bytes may be cleared as they are.
  static_assert(__is_trivially_copyable(ResetState), "ResetState is plain bytes");
  memset(static_cast<void*>(static_cast<ResetState*>(this)), 0, sizeof(ResetState));
  decoder_.reset();
  queue_.reset(0);
  reference_.reset(0, counts_per_step_);
  soft_limit_index_ = UINT32_MAX;
  armed_limits_ = kMotorsOff.armed_limits;
  hello_pending_ = true;
  save_carry();
}

void Controller::save_carry() {
  const uint32_t done = queue_.done_index();
  carry_->session_id = session_id_;
  carry_->done_index = done;
  carry_->check = carry_check(session_id_, done);
}

bool Controller::execute_command(uint8_t type, NakReason* reason) {
  *reason = NakReason::kBadState;
  switch (static_cast<MessageType>(type)) {
    case MessageType::kPause:
      return pause(HoldReason::kHostPause);
    case MessageType::kResume:
      return resume();
    case MessageType::kAbort:
      abort(JobEnd::kHostAbort);
      return true;
    case MessageType::kClearFault:
      if (state_ != ControllerState::kFault) return true;
      // A pressed limit switch does not keep the fault: the way off it is a jog away from it.
      if (sample_.estop) return false;
      fault_ = FaultCode::kNone;
      internal_fault_ = InternalFault::kNone;
      fault_detail_ = 0;
      end_job();
      return true;
    default:
      *reason = NakReason::kUnknownType;
      return false;
  }
}

bool Controller::pause(HoldReason reason) {
  if (!in_job()) return false;
  if (state_ == ControllerState::kRunning) enter_state(ControllerState::kStopping);
  if (hold_reason_ != reason) {
    hold_reason_ = reason;
    status_pending_ = true;
  }
  return true;
}

bool Controller::resume() {
  if (!in_job()) return false;
  if (state_ != ControllerState::kRunning) {
    hold_reason_ = HoldReason::kNone;
    enter_state(ControllerState::kRunning);
  }
  return true;
}

void Controller::abort(JobEnd how) {
  drive_x_ = 0;
  drive_y_ = 0;
  queue_.reset(queue_.done_index());
  if (state_ == ControllerState::kFault) return;
  if (in_job()) job_end_ = how;
  // A homing aborted leaves its axes not homed (execute_home cleared them).
  end_job();
}

bool Controller::start_job(const StartMsg& start, NakReason* reason) {
  *reason = NakReason::kBadState;
  if (state_ != ControllerState::kIdle) return false;
  *reason = NakReason::kNotHomed;
  if (!homed()) return false;
  *reason = NakReason::kOutsideTravel;
  if (!inside_travel(start.start_x_steps, start.start_y_steps, true)) return false;
  const int32_t cps = counts_per_step_;
  const int32_t origin_x = zero_x_ + start.start_x_steps * cps;
  const int32_t origin_y = zero_y_ + start.start_y_steps * cps;
  *reason = NakReason::kNotAtStart;
  if (magnitude_exceeds(sample_.encoder_x - origin_x, config_.tolerance_counts) ||
      magnitude_exceeds(sample_.encoder_y - origin_y, config_.tolerance_counts)) {
    return false;
  }
  first_index_ = start.first_index;
  end_index_ = start.end_index;
  queue_.reset(start.first_index);
  reference_.reset(start.first_index, counts_per_step_);
  origin_x_ = origin_x;
  origin_y_ = origin_y;
  job_start_ = {start.start_x_steps, start.start_y_steps};
  limit_checked_index_ = start.first_index;
  limit_checked_point_ = job_start_;
  soft_limit_index_ = UINT32_MAX;
  reset_servos(measured_x(), measured_y());
  // The path turns at every code boundary: the servos track its reference smoothed.
  servo_x_.smooth_reference();
  servo_y_.smooth_reference();
  done_position_ = {0, 0};
  underruns_ = 0;
  in_underrun_ = false;
  hold_reason_ = HoldReason::kNone;
  job_end_ = JobEnd::kNone;
  save_carry();
  enter_state(ControllerState::kRunning);
  set_nozzle(true);  // down; the reference waits nozzle_settle_ms (run_motion)
  return true;
}

void Controller::end_job() {
  drive_x_ = 0;
  drive_y_ = 0;
  queue_.reset(queue_.done_index());
  hold_reason_ = HoldReason::kNone;
  enter_state(ControllerState::kIdle);
}

void Controller::enter_state(ControllerState state) {
  if (state_ != state) {
    state_ = state;
    status_pending_ = true;
  }
  if (!in_job()) set_nozzle(false);  // down only in a job
}

void Controller::enter_fault(FaultCode fault, InternalFault internal, uint8_t detail) {
  drive_x_ = 0;
  drive_y_ = 0;
  if (state_ == ControllerState::kFault) return;  // the first cause stays latched
  if (in_job()) job_end_ = JobEnd::kFault;
  fault_ = fault;
  internal_fault_ = internal;
  fault_detail_ = detail;
  hold_reason_ = HoldReason::kNone;
  enter_state(ControllerState::kFault);
}

__attribute__((noinline)) void Controller::set_nozzle(bool down) {
  if (nozzle_down_ != down) {
    nozzle_down_ = down;
    nozzle_tick_ = tick_;
    status_pending_ = true;
  }
}

}  // namespace core
}  // namespace autoseal
