#include "autoseal/core/controller.h"

namespace autoseal {
namespace core {

namespace {

// Worst-case wire size of one reply (STATUS is the largest controller message).
constexpr size_t kStatusBodySize = 49;
constexpr size_t kMaxReplyWireSize =
    cobs_max_encoded_size(kFrameHeaderSize + kStatusBodySize + kFrameCrcSize) + 2;
// Handling one frame sends at most one reply; a pending STATUS may come on top of it.
constexpr uint16_t kTxReserve = static_cast<uint16_t>(2 * kMaxReplyWireSize);
static_assert(kTxReserve <= SerialTx::kCapacity, "TX ring too small for two replies");

void count(uint16_t* counter) {
  if (*counter != UINT16_MAX) ++*counter;
}

constexpr uint32_t kCarryKey = 0xA5C3E10Fu;
uint32_t carry_check(uint32_t session_id, uint32_t done_index) {
  return (session_id ^ kCarryKey) + (done_index * 2654435761u);
}

int32_t abs32(int32_t v) { return v < 0 ? -v : v; }
int16_t abs16(int16_t v) { return static_cast<int16_t>(v < 0 ? -v : v); }

bool is_command(uint8_t type) {
  switch (static_cast<MessageType>(type)) {
    case MessageType::kStart:
    case MessageType::kPause:
    case MessageType::kResume:
    case MessageType::kAbort:
    case MessageType::kClearFault:
      return true;
    default:
      return false;
  }
}

NakReason nak_for(DecodeResult result) {
  return result == DecodeResult::kBadLength ? NakReason::kBadLength : NakReason::kBadField;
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
  save_carry();
}

void Controller::save_carry() {
  const uint32_t done = queue_.done_index();
  carry_->session_id = session_id_;
  carry_->done_index = done;
  carry_->check = carry_check(session_id_, done);
}

// --- protocol -----------------------------------------------------------------------------

void Controller::service() {
  // At most one frame sent or one received frame handled per call, so a main-loop pass stays
  // well inside one control period on the AVR and the next tick is never late.
  if (ack_pending_) {
    if (tx_.free_space() < kMaxReplyWireSize) return;  // it must go before any later reply
    ack_pending_ = false;
    send_ack(ack_pending_seq_);
    return;
  }
  if (hello_pending_ && tx_.free_space() >= kMaxReplyWireSize) {
    hello_pending_ = false;
    send_hello();
    return;
  }
  if (status_pending_ && tx_.free_space() >= kMaxReplyWireSize) {
    status_pending_ = false;
    send_status();
    return;
  }
  uint8_t byte = 0;
  while (tx_.free_space() >= kTxReserve && rx_.pop(&byte)) {
    const FrameStatus status = decoder_.push(byte);
    if (status != FrameStatus::kPending) {
      handle_frame(status);
      return;
    }
  }
}

void Controller::handle_frame(FrameStatus status) {
  if (status != FrameStatus::kFrame) {
    count(status == FrameStatus::kBadCrc ? &link_.crc_errors : &link_.framing_errors);
    if (!corrupt_nak_sent_ || tick_ - last_corrupt_nak_tick_ >= corrupt_nak_interval_ticks_) {
      corrupt_nak_sent_ = true;
      last_corrupt_nak_tick_ = tick_;
      send_nak(0, NakReason::kCorruptFrame);
    }
    return;
  }
  count(&link_.frames_ok);
  const uint8_t type = decoder_.type();
  const uint8_t seq = decoder_.seq();
  if (!is_host_message(type)) {
    send_nak(seq, NakReason::kUnknownType);
    return;
  }
  last_rx_tick_ = tick_;
  if (is_command(type)) {
    handle_command(type, seq);
    return;
  }
  switch (static_cast<MessageType>(type)) {
    case MessageType::kConnect: {
      const DecodeResult r = empty_body_result();
      if (r == DecodeResult::kOk) {
        send_hello();
      } else {
        send_nak(seq, nak_for(r));
      }
      return;
    }
    case MessageType::kGetStatus: {
      const DecodeResult r = empty_body_result();
      if (r == DecodeResult::kOk) {
        send_status();
      } else {
        send_nak(seq, nak_for(r));
      }
      return;
    }
    case MessageType::kHeartbeat: {
      const DecodeResult r = empty_body_result();
      if (r == DecodeResult::kOk) {
        send_ack(seq);
      } else {
        send_nak(seq, nak_for(r));
      }
      return;
    }
    case MessageType::kCodes:
      handle_codes(seq);
      return;
    default:
      send_nak(seq, NakReason::kUnknownType);
      return;
  }
}

// CONNECT, GET_STATUS, HEARTBEAT, PAUSE, RESUME, ABORT and CLEAR_FAULT have no body (messages.h);
// one check for all, rather than a decoder instance per type in the firmware's flash.
DecodeResult Controller::empty_body_result() const {
  return decoder_.body_size() == 0 ? DecodeResult::kOk : DecodeResult::kBadLength;
}

void Controller::handle_command(uint8_t type, uint8_t seq) {
  // Length and fields first: a malformed retransmission is refused, not taken for a duplicate.
  DecodeResult r = DecodeResult::kOk;
  StartMsg start = {};
  switch (static_cast<MessageType>(type)) {
    case MessageType::kStart: r = decode_message(decoder_, &start); break;
    case MessageType::kPause:
    case MessageType::kResume:
    case MessageType::kAbort:
    case MessageType::kClearFault: r = empty_body_result(); break;
    default: break;
  }
  if (r != DecodeResult::kOk) {
    send_nak(seq, nak_for(r));
    return;
  }
  if (last_command_type_ == type && last_command_seq_ == seq) {
    count(&link_.duplicates);
    send_ack(seq);
    return;
  }
  NakReason reason = NakReason::kBadState;
  bool accepted = false;
  if (type == static_cast<uint8_t>(MessageType::kStart)) {
    accepted = state_ == ControllerState::kIdle;
    if (accepted) start_job(start);
  } else {
    accepted = execute_command(type, &reason);
  }
  if (!accepted) {
    send_nak(seq, reason);
    return;
  }
  last_command_type_ = type;
  last_command_seq_ = seq;
  send_ack(seq);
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
      end_job();
      return true;
    default:
      *reason = NakReason::kUnknownType;
      return false;
  }
}

void Controller::handle_codes(uint8_t seq) {
  CodesMsg codes;
  const DecodeResult r = decode_message(decoder_, &codes);
  if (r != DecodeResult::kOk) {
    send_nak(seq, nak_for(r));
    return;
  }
  if (state_ != ControllerState::kRunning && state_ != ControllerState::kStopping &&
      state_ != ControllerState::kHold) {
    send_nak(seq, NakReason::kBadState);
    return;
  }
  const uint32_t next = queue_.next_index();
  const uint32_t end = codes.first_index + codes.count;  // is_valid keeps this from overflowing
  if (codes.first_index < first_index_ || end > end_index_) {
    send_nak(seq, NakReason::kBadField);
    return;
  }
  if (codes.first_index > next) {
    send_nak(seq, NakReason::kGap);
    return;
  }
  if (end <= next) {
    count(&link_.duplicates);
    send_ack(seq);
    return;
  }
  if (queue_.free_space() == 0) {
    send_nak(seq, NakReason::kQueueFull);
    return;
  }
  if (codes.first_index < next) count(&link_.duplicates);
  const uint16_t skip = static_cast<uint16_t>(next - codes.first_index);
  queue_.push_packed(codes.packed, skip, static_cast<uint16_t>(codes.count - skip));
  // The ACK goes out in the next pass: queueing and answering in one would make the longest
  // main-loop pass on the AVR.
  ack_pending_ = true;
  ack_pending_seq_ = seq;
}

template <typename Message>
void Controller::send(const Message& message) {
  // Only the body is per message type; framing and queueing are shared (flash on the AVR).
  uint8_t body[kMaxBodySize];
  ByteWriter writer(body, sizeof body);
  write_body(message, writer);
  const bool valid = writer.ok() && is_valid(message);
  send_frame(static_cast<uint8_t>(Message::kType), body, valid ? writer.size() : 0, valid);
}

void Controller::send_frame(uint8_t type, const uint8_t* body, size_t body_size, bool valid) {
  uint8_t wire[kMaxWireFrameSize];
  const size_t n = valid ? encode_frame(type, tx_seq_, body, body_size, wire, sizeof wire) : 0;
  // A 0x00 before the frame too: line noise then ends there instead of spoiling this frame.
  if (n == 0 || n + 1 > tx_.free_space()) {
    // An unencodable reply or a full ring is a firmware bug: every caller checked for room.
    enter_fault(FaultCode::kInternal);
    return;
  }
  ++tx_seq_;
  tx_.push(kFrameDelimiter);
  for (size_t i = 0; i < n; ++i) {
    tx_.push(wire[i]);
  }
}

void Controller::send_ack(uint8_t seq) {
  AckMsg ack;
  ack.session_id = session_id_;
  ack.acked_seq = seq;
  ack.state = state_;
  ack.next_index = queue_.next_index();
  ack.done_index = queue_.done_index();
  ack.credit = queue_.free_space();
  send(ack);
}

void Controller::send_nak(uint8_t seq, NakReason reason) {
  NakMsg nak;
  nak.session_id = session_id_;
  nak.rejected_seq = seq;
  nak.reason = reason;
  nak.next_index = queue_.next_index();
  count(&link_.naks_sent);
  send(nak);
}

void Controller::send_status() { send(status()); }

void Controller::send_hello() { send(hello()); }

HelloMsg Controller::hello() const {
  HelloMsg h;
  h.protocol_version = kProtocolVersion;
  h.firmware_major = kFirmwareMajor;
  h.firmware_minor = kFirmwareMinor;
  h.firmware_patch = kFirmwarePatch;
  h.session_id = session_id_;
  h.queue_capacity = CodeQueue::kCapacity;
  h.counts_per_step = counts_per_step_;
  h.step_um = config_.step_um;
  h.max_codes_per_frame = kMaxCodesPerFrame;
  h.reset_cause = reset_cause_;
  h.previous_session_id = previous_session_id_;
  h.previous_done_index = previous_done_index_;
  return h;
}

StatusMsg Controller::status() const {
  StatusMsg s;
  s.session_id = session_id_;
  s.state = state_;
  s.fault = fault_;
  s.hold_reason = hold_reason_;
  s.done_index = queue_.done_index();
  s.next_index = queue_.next_index();
  s.end_index = end_index_;
  s.position_x_steps = done_position_.x;
  s.position_y_steps = done_position_.y;
  s.encoder_x = sample_.encoder_x;
  s.encoder_y = sample_.encoder_y;
  s.queue_used = queue_.used();
  s.underruns = underruns_;
  s.link = link_;
  return s;
}

// --- job and states -----------------------------------------------------------------------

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

void Controller::enter_fault(FaultCode fault) {
  drive_x_ = 0;
  drive_y_ = 0;
  if (state_ == ControllerState::kFault) return;  // the first cause stays latched
  fault_ = fault;
  hold_reason_ = HoldReason::kNone;
  enter_state(ControllerState::kFault);
}

// --- control loop -------------------------------------------------------------------------

ActuatorCommand Controller::control_tick(const SensorSample& in) {
  ++tick_;
  sample_ = in;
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
      break;
  }
  drive_x_ = 0;
  drive_y_ = 0;
  return kMotorsOff;
}

bool Controller::stalled(uint16_t* ticks, int16_t drive, int32_t counts,
                         int32_t* last_counts) const {
  if (abs16(drive) < config_.stall_pwm || counts != *last_counts) {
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
    enter_fault(FaultCode::kInternal);
    return kMotorsOff;
  }
  reference_.tick(queue_, available_end, state_ != ControllerState::kRunning, config_);

  const int32_t x = measured_x();
  const int32_t y = measured_y();
  drive_x_ = servo_x_.update(reference_.position_x_q8(), reference_.velocity_x_q8(), x, config_);
  drive_y_ = servo_y_.update(reference_.position_y_q8(), reference_.velocity_y_q8(), y, config_);

  const int32_t limit_q8 = config_.following_error_limit_counts * 256;
  if (abs32(servo_x_.error_q8()) > limit_q8) {
    enter_fault(FaultCode::kFollowingErrorX);
  } else if (abs32(servo_y_.error_q8()) > limit_q8) {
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
    if (!in_underrun_) count(&underruns_);
    in_underrun_ = true;
  } else if (!queue_.empty()) {
    in_underrun_ = false;
  }
  if (state_ == ControllerState::kStopping && !reference_.moving() &&
      abs32(servo_x_.velocity_q8()) <= config_.settle_speed_counts * 256 &&
      abs32(servo_y_.velocity_q8()) <= config_.settle_speed_counts * 256) {
    enter_state(ControllerState::kHold);
  }
  const bool valve = state_ != ControllerState::kHold && reference_.moving();
  const ActuatorCommand out = {drive_x_, drive_y_, valve};
  return out;
}

bool Controller::code_reached(uint32_t index, LatticePoint target, bool settle) const {
  const StepDelta d = delta_of(queue_.at(index));
  const bool has_next = index + 1 < queue_.next_index();
  const StepDelta next = has_next ? delta_of(queue_.at(index + 1)) : StepDelta{0, 0};
  const int32_t cps = counts_per_step_;
  const int32_t error[2] = {measured_x() - target.x * cps, measured_y() - target.y * cps};
  const int32_t direction[2] = {d.dx, d.dy};
  const int32_t next_direction[2] = {next.dx, next.dy};
  const int32_t speed[2] = {servo_x_.velocity_q8(), servo_y_.velocity_q8()};
  // The job's last code lands within half the tolerance at a quarter of the settle speed: the
  // motors go off right after it, and a closed path must end where it began.
  const uint8_t last = index + 1 == end_index_ ? 1 : 0;
  const int32_t settle_tolerance = config_.tolerance_counts >> last;
  const int32_t settle_speed_q8 = config_.settle_speed_counts << (8 - 2 * last);
  for (int axis = 0; axis < 2; ++axis) {
    if (settle) {
      if (abs32(error[axis]) > settle_tolerance) return false;
      if (abs32(speed[axis]) > settle_speed_q8) return false;
    } else if (direction[axis] != 0) {
      // A moving axis has reached its target, or passed it.
      if (error[axis] * direction[axis] < -config_.tolerance_counts) return false;
    } else if (next_direction[axis] != 0) {
      // Still in this code, moving in the next: at the target or already on its way.
      if (error[axis] * next_direction[axis] < -config_.tolerance_counts) return false;
    } else if (abs32(error[axis]) > config_.tolerance_counts) {
      return false;
    }
  }
  return true;
}

void Controller::complete_codes() {
  // Codes the reference has passed, oldest first. If the carriage has reached a later one it has
  // been through the earlier ones too (a reversal it turned short of, say): they complete with
  // it, so completion can never stall behind a code the carriage missed by a hair.
  const uint32_t first = queue_.done_index();
  const uint32_t passed = reference_.index();
  LatticePoint target = done_position_;
  uint32_t reached_end = first;
  LatticePoint reached_target = target;
  for (uint32_t index = first; index < passed; ++index) {
    const StepDelta d = delta_of(queue_.at(index));
    target.x += d.dx;
    target.y += d.dy;
    // The job's last code, and every code in stop-and-go mode, ends at rest on its target.
    const bool settle = !config_.blend || index + 1 == end_index_;
    if (code_reached(index, target, settle)) {
      reached_end = index + 1;
      reached_target = target;
    }
  }
  for (uint32_t index = first; index < reached_end; ++index) {
    const DirectionCode code = queue_.at(index);
    const StepDelta d = delta_of(code);
    done_position_.x += d.dx;
    done_position_.y += d.dy;
    queue_.pop();
    if (observer_ != nullptr) {
      const CodeDone done = {index, code, done_position_, measured_x(), measured_y(), tick_};
      observer_(observer_context_, done);
    }
  }
  if (reached_end != first) save_carry();
  if (done_position_.x != reached_target.x || done_position_.y != reached_target.y) {
    enter_fault(FaultCode::kInternal);
  }
}

}  // namespace core
}  // namespace autoseal
