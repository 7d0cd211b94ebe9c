// The controller's job state machine: boot (and the reset carry that reports the previous
// session), START, the commands PAUSE, RESUME, ABORT and CLEAR_FAULT, the end of a job and the
// latched fault. It does not parse frames (controller_endpoint.cpp) or move the carriage
// (controller_safety.cpp); it sets the state those parts read. One class with the other parts
// (controller.h), split by concern into files.
#include "autoseal/core/controller.h"

namespace autoseal {
namespace core {

namespace {

constexpr uint32_t kCarryKey = 0xA5C3E10Fu;
uint32_t carry_check(uint32_t session_id, uint32_t done_index) {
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
  state_ = ControllerState::kIdle;
  fault_ = FaultCode::kNone;
  internal_fault_ = InternalFault::kNone;
  hold_reason_ = HoldReason::kNone;
  tick_ = 0;
  decoder_.reset();
  queue_.reset(0);
  reference_.reset(0, counts_per_step_);
  end_index_ = 0;
  first_index_ = 0;
  done_position_ = {0, 0};
  underruns_ = 0;
  in_underrun_ = false;
  last_rx_tick_ = 0;
  drive_x_ = 0;
  drive_y_ = 0;
  tx_seq_ = 0;
  last_command_type_ = 0;
  last_command_seq_ = 0;
  corrupt_nak_sent_ = false;
  link_ = {};
  hello_pending_ = true;
  status_pending_ = false;
  ack_pending_ = false;
  frame_pending_ = false;
  status_built_ = false;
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
      if (state_ == ControllerState::kIdle || state_ == ControllerState::kFault) return false;
      if (state_ == ControllerState::kRunning) enter_state(ControllerState::kStopping);
      if (hold_reason_ != HoldReason::kHostPause) {
        hold_reason_ = HoldReason::kHostPause;
        status_pending_ = true;
      }
      return true;
    case MessageType::kResume:
      if (state_ == ControllerState::kIdle || state_ == ControllerState::kFault) return false;
      if (state_ != ControllerState::kRunning) {
        hold_reason_ = HoldReason::kNone;
        enter_state(ControllerState::kRunning);
      }
      return true;
    case MessageType::kAbort:
      drive_x_ = 0;
      drive_y_ = 0;
      queue_.reset(queue_.done_index());
      if (state_ != ControllerState::kFault) end_job();
      return true;
    case MessageType::kClearFault:
      if (state_ != ControllerState::kFault) return true;
      if (sample_.estop) return false;
      fault_ = FaultCode::kNone;
      internal_fault_ = InternalFault::kNone;
      end_job();
      return true;
    default:
      *reason = NakReason::kUnknownType;
      return false;
  }
}

void Controller::start_job(const StartMsg& start) {
  first_index_ = start.first_index;
  end_index_ = start.end_index;
  queue_.reset(start.first_index);
  reference_.reset(start.first_index, counts_per_step_);
  origin_x_ = sample_.encoder_x;
  origin_y_ = sample_.encoder_y;
  servo_x_.reset(0);
  servo_y_.reset(0);
  done_position_ = {0, 0};
  underruns_ = 0;
  in_underrun_ = false;
  stall_ticks_x_ = 0;
  stall_ticks_y_ = 0;
  stall_counts_x_ = 0;
  stall_counts_y_ = 0;
  hold_reason_ = HoldReason::kNone;
  save_carry();
  enter_state(ControllerState::kRunning);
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
}

void Controller::enter_fault(FaultCode fault, InternalFault internal) {
  drive_x_ = 0;
  drive_y_ = 0;
  if (state_ == ControllerState::kFault) return;  // the first cause stays latched
  fault_ = fault;
  internal_fault_ = internal;
  hold_reason_ = HoldReason::kNone;
  enter_state(ControllerState::kFault);
}

}  // namespace core
}  // namespace autoseal
