// The controller's protocol endpoint: it drains the RX ring into the frame decoder, checks each
// frame's type and body, answers with ACK, NAK, HELLO or STATUS, queues the codes of CODES frames
// and frames every reply into the TX ring. It decides nothing about the job: commands go to the
// state machine (controller_states.cpp), and motion, safety and code completion live in their own
// parts. One class with the other parts (controller.h), split by concern into files.
#include "autoseal/core/controller.h"
#include "autoseal/core/fixed_point.h"
#include "autoseal/message_layout.h"

namespace autoseal {
namespace core {

namespace {

// Worst-case wire size of one reply (messages.h: STATUS is the largest controller message).
constexpr size_t kMaxReplyWireSize =
    cobs_max_encoded_size(kFrameHeaderSize + kMaxControllerBodySize + kFrameCrcSize) + 2;
// Handling one frame sends at most one reply; a pending STATUS may come on top of it.
constexpr uint16_t kTxReserve = static_cast<uint16_t>(2 * kMaxReplyWireSize);
static_assert(kTxReserve <= SerialTx::kCapacity, "TX ring too small for two replies");

// Every reply is held to its message's rules (is_valid) before it goes out on the host's build of
// the core (every test and sealsim run): one that breaks them is FAULT(INTERNAL,
// REPLY_UNENCODABLE). The AVR image leaves that to the receiver, which checks every frame it
// gets (sealsend does): the same core, without ~360 bytes of its flash.
#if defined(__AVR__)
constexpr bool kCheckOwnReplies = false;
#else
constexpr bool kCheckOwnReplies = true;
#endif

bool is_command(uint8_t type) {
  switch (static_cast<MessageType>(type)) {
    case MessageType::kStart:
    case MessageType::kPause:
    case MessageType::kResume:
    case MessageType::kAbort:
    case MessageType::kClearFault:
    case MessageType::kHome:
    case MessageType::kMoveTo:
    case MessageType::kJog:
      return true;
    default:
      return false;
  }
}

NakReason nak_for(DecodeResult result) {
  return result == DecodeResult::kBadLength ? NakReason::kBadLength : NakReason::kBadField;
}

}  // namespace

void Controller::service() {
  // One bounded step per call: one reply sent, one received frame handled, or at most
  // kRxBytesPerService bytes decoded. So the protocol's share of a main-loop pass stays far below
  // a control period on the AVR and the next tick is never late, whatever the host sends.
  if (units_step_ < kMachineUnitsSteps) {
    derive_machine_units_step(config_, &units_, units_step_);
    ++units_step_;
    return;
  }
  if (status_built_) {
    if (tx_.free_space() < kMaxReplyWireSize) return;  // its snapshot goes before anything else
    status_built_ = false;
    send(status_snapshot_);
    return;
  }
  if (ack_pending_) {
    if (tx_.free_space() < kMaxReplyWireSize) return;  // it must go before any later reply
    ack_pending_ = false;
    send_ack(ack_pending_seq_);
    return;
  }
  if (frame_pending_ && tx_.free_space() >= kTxReserve) {
    frame_pending_ = false;
    handle_frame(frame_status_);
    return;
  }
  if (hello_pending_ && tx_.free_space() >= kMaxReplyWireSize) {
    hello_pending_ = false;
    send_hello();
    return;
  }
  if (status_pending_ && tx_.free_space() >= kMaxReplyWireSize) {
    status_pending_ = false;
    build_status();
    return;
  }
  // The decoder holds a finished frame until it is handled: no byte goes in before that.
  if (frame_pending_ || tx_.free_space() < kTxReserve) return;
  uint8_t byte = 0;
  for (uint8_t n = 0; n < kRxBytesPerService && rx_.pop(&byte); ++n) {
    const FrameStatus status = decoder_.push(byte);
    if (status != FrameStatus::kPending) {
      // Handled in the next call: decoding and answering in one would make the longest pass.
      frame_pending_ = true;
      frame_status_ = status;
      return;
    }
  }
}

void Controller::handle_frame(FrameStatus status) {
  if (status != FrameStatus::kFrame) {
    count_saturated(status == FrameStatus::kBadCrc ? &link_.crc_errors : &link_.framing_errors);
    if (!corrupt_nak_sent_ || tick_ - last_corrupt_nak_tick_ >= config_.corrupt_nak_interval_ms) {
      corrupt_nak_sent_ = true;
      last_corrupt_nak_tick_ = tick_;
      send_nak(0, NakReason::kCorruptFrame);
    }
    return;
  }
  count_saturated(&link_.frames_ok);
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
        build_status();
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
    case MessageType::kGetSetting:
    case MessageType::kSetSetting:
    case MessageType::kSaveSettings:
      handle_settings(type, seq);  // controller_settings.cpp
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

__attribute__((noinline)) void Controller::handle_command(uint8_t type, uint8_t seq) {
  // Length and fields first: a malformed retransmission is refused, not taken for a duplicate.
  DecodeResult r = DecodeResult::kOk;
  // One of them per frame: a union keeps the AVR's stack frame small (offsets below 64 bytes
  // address without pointer arithmetic).
  union {
    StartMsg start;
    HomeMsg home;
    MoveToMsg move;
    JogMsg jog;
  } m;
  switch (static_cast<MessageType>(type)) {
    case MessageType::kStart: r = decode_message(decoder_, &m.start); break;
    case MessageType::kHome: r = decode_message(decoder_, &m.home); break;
    case MessageType::kMoveTo: r = decode_message(decoder_, &m.move); break;
    case MessageType::kJog: r = decode_message(decoder_, &m.jog); break;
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
    count_saturated(&link_.duplicates);
    send_ack(seq);
    return;
  }
  NakReason reason = NakReason::kBadState;
  bool accepted = false;
  switch (static_cast<MessageType>(type)) {
    case MessageType::kStart: accepted = start_job(m.start, &reason); break;
    case MessageType::kHome: accepted = execute_home(m.home, &reason); break;
    case MessageType::kMoveTo: accepted = execute_move_to(m.move, &reason); break;
    case MessageType::kJog: accepted = execute_jog(m.jog, &reason); break;
    default: accepted = execute_command(type, &reason); break;
  }
  if (!accepted) {
    send_nak(seq, reason);
    return;
  }
  last_command_type_ = type;
  last_command_seq_ = seq;
  send_ack(seq);
}

void Controller::handle_codes(uint8_t seq) {
  CodesView codes;  // the codes stay in the decoder's frame, queued from there
  const DecodeResult r = decode_codes(decoder_.body(), decoder_.body_size(), &codes);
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
    count_saturated(&link_.duplicates);
    send_ack(seq);
    return;
  }
  if (queue_.free_space() == 0) {
    send_nak(seq, NakReason::kQueueFull);
    return;
  }
  if (codes.first_index < next) count_saturated(&link_.duplicates);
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
  if (PackedBody<Message>::value) {  // the struct's bytes are the body (message_layout.h)
    const bool valid = !kCheckOwnReplies || is_valid(message);
    send_frame(static_cast<uint8_t>(Message::kType), reinterpret_cast<const uint8_t*>(&message),
               valid ? sizeof message : 0, valid);
    return;
  }
  uint8_t body[kMaxBodySize];
  ByteWriter writer(body, sizeof body);
  write_body(message, writer);
  const bool valid = writer.ok() && is_valid(message);
  send_frame(static_cast<uint8_t>(Message::kType), body, valid ? writer.size() : 0, valid);
}

// SETTING's reply is sent from controller_settings.cpp.
template void Controller::send<SettingMsg>(const SettingMsg& message);

void Controller::send_frame(uint8_t type, const uint8_t* body, size_t body_size, bool valid) {
  // A 0x00 before the frame too: line noise then ends there instead of spoiling this frame.
  uint8_t wire[1 + kMaxWireFrameSize];
  wire[0] = kFrameDelimiter;
  const size_t n =
      valid ? encode_frame(type, tx_seq_, body, body_size, wire + 1, sizeof wire - 1) : 0;
  // An unencodable reply or a full ring is a firmware bug: every caller checked for room.
  if (n == 0) {
    enter_fault(FaultCode::kInternal, InternalFault::kReplyUnencodable);
    return;
  }
  if (!tx_.push(wire, static_cast<uint16_t>(n + 1))) {
    enter_fault(FaultCode::kInternal, InternalFault::kTxRingFull);
    return;
  }
  ++tx_seq_;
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
  count_saturated(&link_.naks_sent);
  send(nak);
}

// A STATUS in two passes: the snapshot in this one, its body, framing and sending in the next
// (together they would make the longest main-loop pass on the AVR).
void Controller::build_status() {
  fill_status(&status_snapshot_);
  status_built_ = true;
}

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
  h.travel_x_mm = config_.travel_x_mm;
  h.travel_y_mm = config_.travel_y_mm;
  h.homing_seek_mm_s = config_.homing_seek_mm_s;
  h.homing_feed_mm_s = config_.homing_feed_mm_s;
  h.homing_pulloff_um = config_.homing_pulloff_um;
  h.settings_count = kSettingsCount;
  h.settings_origin = settings_origin_;
  return h;
}

StatusMsg Controller::status() const {
  StatusMsg s;
  fill_status(&s);
  return s;
}

// In place: on the AVR no temporary to copy into the snapshot (noclone: `status` stays a pointer,
// its fields reached at small offsets from it).
__attribute__((noinline, noclone)) void Controller::fill_status(StatusMsg* status) const {
  StatusMsg& s = *status;
  s.session_id = session_id_;
  s.state = state_;
  s.fault = fault_;
  s.internal_fault = internal_fault_;
  s.hold_reason = hold_reason_;
  s.done_index = queue_.done_index();
  s.next_index = queue_.next_index();
  s.end_index = end_index_;
  s.position_x_steps = job_start_.x + done_position_.x;
  s.position_y_steps = job_start_.y + done_position_.y;
  s.encoder_x = sample_.encoder_x;
  s.encoder_y = sample_.encoder_y;
  s.queue_used = queue_.used();
  s.underruns = underruns_;
  s.link = link_;
  s.machine_x_counts = machine_x_counts();
  s.machine_y_counts = machine_y_counts();
  s.fault_detail = fault_detail_;
  uint8_t inputs = static_cast<uint8_t>(sample_.switches & 0x0F);
  if ((buttons_ & kButtonCycleStart) != 0) inputs = static_cast<uint8_t>(inputs | kInputCycleStart);
  if ((buttons_ & kButtonFeedHold) != 0) inputs = static_cast<uint8_t>(inputs | kInputFeedHold);
  if ((buttons_ & kButtonAbort) != 0) inputs = static_cast<uint8_t>(inputs | kInputAbort);
  if (sample_.estop) inputs = static_cast<uint8_t>(inputs | kInputEstop);
  s.inputs = inputs;
  uint8_t flags = 0;
  if (homed()) flags = static_cast<uint8_t>(flags | kFlagHomed);
  if (valve_open_) flags = static_cast<uint8_t>(flags | kFlagValveOpen);
  if (nozzle_down_) flags = static_cast<uint8_t>(flags | kFlagNozzleDown);
  s.flags = static_cast<uint8_t>(flags | settings_flags());
  s.settings_origin = settings_origin_;
  s.job_end = job_end_;
}

}  // namespace core
}  // namespace autoseal
