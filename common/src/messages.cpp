#include "autoseal/messages.h"

#include <string.h>

namespace autoseal {

namespace {

// Reads nothing: the message has no body.
bool read_empty(ByteReader& r) { return r.done(); }

template <typename Enum>
Enum read_enum(ByteReader& r) {
  return static_cast<Enum>(r.u8());
}

template <typename Enum>
void write_enum(ByteWriter& w, Enum value) {
  w.u8(static_cast<uint8_t>(value));
}

bool below(uint8_t value, uint8_t count) { return value < count; }

}  // namespace

bool is_host_message(uint8_t type) {
  return type >= static_cast<uint8_t>(MessageType::kConnect) &&
         type <= static_cast<uint8_t>(MessageType::kGetStatus);
}

bool is_controller_message(uint8_t type) {
  return type >= static_cast<uint8_t>(MessageType::kHello) &&
         type <= static_cast<uint8_t>(MessageType::kStatus);
}

const char* message_type_name(uint8_t type) {
  switch (static_cast<MessageType>(type)) {
    case MessageType::kConnect: return "CONNECT";
    case MessageType::kStart: return "START";
    case MessageType::kCodes: return "CODES";
    case MessageType::kPause: return "PAUSE";
    case MessageType::kResume: return "RESUME";
    case MessageType::kAbort: return "ABORT";
    case MessageType::kHeartbeat: return "HEARTBEAT";
    case MessageType::kClearFault: return "CLEAR_FAULT";
    case MessageType::kGetStatus: return "GET_STATUS";
    case MessageType::kHello: return "HELLO";
    case MessageType::kAck: return "ACK";
    case MessageType::kNak: return "NAK";
    case MessageType::kStatus: return "STATUS";
  }
  return "UNKNOWN";
}

const char* controller_state_name(ControllerState state) {
  switch (state) {
    case ControllerState::kIdle: return "IDLE";
    case ControllerState::kRunning: return "RUNNING";
    case ControllerState::kStopping: return "STOPPING";
    case ControllerState::kHold: return "HOLD";
    case ControllerState::kFault: return "FAULT";
  }
  return "UNKNOWN";
}

const char* fault_code_name(FaultCode fault) {
  switch (fault) {
    case FaultCode::kNone: return "none";
    case FaultCode::kEmergencyStop: return "emergency stop";
    case FaultCode::kStallX: return "X motor stalled";
    case FaultCode::kStallY: return "Y motor stalled";
    case FaultCode::kFollowingErrorX: return "X following error over limit";
    case FaultCode::kFollowingErrorY: return "Y following error over limit";
    case FaultCode::kInternal: return "internal firmware error";
  }
  return "unknown fault";
}

const char* internal_fault_name(InternalFault reason) {
  switch (reason) {
    case InternalFault::kNone: return "none";
    case InternalFault::kReplyUnencodable: return "internal: a reply could not be encoded";
    case InternalFault::kTxRingFull: return "internal: no room in the TX ring for a reply";
    case InternalFault::kReferenceOutsideQueue:
      return "internal: the path reference left the queued codes";
    case InternalFault::kCompletionMismatch:
      return "internal: completed codes do not reach their target";
  }
  return "internal: unknown reason";
}

const char* fault_description(FaultCode fault, InternalFault reason) {
  return fault == FaultCode::kInternal && reason != InternalFault::kNone
             ? internal_fault_name(reason)
             : fault_code_name(fault);
}

const char* hold_reason_name(HoldReason reason) {
  switch (reason) {
    case HoldReason::kNone: return "none";
    case HoldReason::kHostPause: return "paused by host";
    case HoldReason::kLinkLost: return "link lost";
  }
  return "unknown";
}

const char* nak_reason_name(NakReason reason) {
  switch (reason) {
    case NakReason::kCorruptFrame: return "corrupt frame";
    case NakReason::kUnknownType: return "unknown message type";
    case NakReason::kBadLength: return "bad body length";
    case NakReason::kBadField: return "field out of range";
    case NakReason::kGap: return "gap in code indices";
    case NakReason::kQueueFull: return "queue full";
    case NakReason::kBadState: return "not allowed in this state";
  }
  return "unknown";
}

const char* reset_cause_name(ResetCause cause) {
  switch (cause) {
    case ResetCause::kUnknown: return "unknown";
    case ResetCause::kPowerOn: return "power-on";
    case ResetCause::kExternal: return "external reset";
    case ResetCause::kBrownOut: return "brown-out";
    case ResetCause::kWatchdog: return "watchdog";
    case ResetCause::kSimulated: return "simulated";
  }
  return "unknown";
}

bool CodesMsg::push(DirectionCode code) {
  if (count >= kMaxCodesPerFrame) {
    return false;
  }
  const uint8_t value = to_value(code);
  uint8_t& byte = packed[count / 2];
  byte = (count % 2 == 0) ? static_cast<uint8_t>(value << 4)
                          : static_cast<uint8_t>((byte & 0xF0) | value);
  ++count;
  return true;
}

// --- validity -----------------------------------------------------------------------------

bool is_valid(const ConnectMsg&) { return true; }
bool is_valid(const PauseMsg&) { return true; }
bool is_valid(const ResumeMsg&) { return true; }
bool is_valid(const AbortMsg&) { return true; }
bool is_valid(const HeartbeatMsg&) { return true; }
bool is_valid(const ClearFaultMsg&) { return true; }
bool is_valid(const GetStatusMsg&) { return true; }

bool is_valid(const StartMsg& m) { return m.end_index > m.first_index; }

bool is_valid(const CodesMsg& m) {
  if (m.count == 0 || m.count > kMaxCodesPerFrame) {
    return false;
  }
  if (m.first_index > UINT32_MAX - m.count) {
    return false;
  }
  // A byte at a time (two codes): this runs for every CODES frame on the AVR.
  const uint8_t full_bytes = static_cast<uint8_t>(m.count / 2);
  for (uint8_t i = 0; i < full_bytes; ++i) {
    const uint8_t byte = m.packed[i];
    if (!is_direction_code(static_cast<uint8_t>(byte >> 4)) ||
        !is_direction_code(static_cast<uint8_t>(byte & 0x0F))) {
      return false;
    }
  }
  if (m.count % 2 == 0) {
    return true;
  }
  const uint8_t last = m.packed[full_bytes];
  return is_direction_code(static_cast<uint8_t>(last >> 4)) && (last & 0x0F) == 0;
}

bool is_valid(const HelloMsg& m) {
  return m.session_id != 0 && m.queue_capacity != 0 && m.counts_per_step != 0 &&
         m.step_um != 0 && m.max_codes_per_frame != 0 &&
         m.max_codes_per_frame <= kMaxCodesPerFrame &&
         below(static_cast<uint8_t>(m.reset_cause), kResetCauseCount) &&
         (m.previous_session_id != 0 || m.previous_done_index == 0) &&
         m.previous_session_id != m.session_id;
}

bool is_valid(const AckMsg& m) {
  return m.session_id != 0 && below(static_cast<uint8_t>(m.state), kControllerStateCount) &&
         m.done_index <= m.next_index;
}

bool is_valid(const NakMsg& m) {
  return m.session_id != 0 && m.reason != static_cast<NakReason>(0) &&
         below(static_cast<uint8_t>(m.reason), kNakReasonCount);
}

bool is_valid(const StatusMsg& m) {
  return m.session_id != 0 && below(static_cast<uint8_t>(m.state), kControllerStateCount) &&
         below(static_cast<uint8_t>(m.fault), kFaultCodeCount) &&
         below(static_cast<uint8_t>(m.internal_fault), kInternalFaultCount) &&
         (m.fault == FaultCode::kInternal) == (m.internal_fault != InternalFault::kNone) &&
         below(static_cast<uint8_t>(m.hold_reason), kHoldReasonCount) &&
         m.done_index <= m.next_index &&
         (m.state == ControllerState::kFault) == (m.fault != FaultCode::kNone);
}

// --- bodies -------------------------------------------------------------------------------

void write_body(const ConnectMsg&, ByteWriter&) {}
void write_body(const PauseMsg&, ByteWriter&) {}
void write_body(const ResumeMsg&, ByteWriter&) {}
void write_body(const AbortMsg&, ByteWriter&) {}
void write_body(const HeartbeatMsg&, ByteWriter&) {}
void write_body(const ClearFaultMsg&, ByteWriter&) {}
void write_body(const GetStatusMsg&, ByteWriter&) {}

bool read_body(ByteReader& r, ConnectMsg*) { return read_empty(r); }
bool read_body(ByteReader& r, PauseMsg*) { return read_empty(r); }
bool read_body(ByteReader& r, ResumeMsg*) { return read_empty(r); }
bool read_body(ByteReader& r, AbortMsg*) { return read_empty(r); }
bool read_body(ByteReader& r, HeartbeatMsg*) { return read_empty(r); }
bool read_body(ByteReader& r, ClearFaultMsg*) { return read_empty(r); }
bool read_body(ByteReader& r, GetStatusMsg*) { return read_empty(r); }

void write_body(const StartMsg& m, ByteWriter& w) {
  w.u32(m.first_index);
  w.u32(m.end_index);
}

bool read_body(ByteReader& r, StartMsg* m) {
  m->first_index = r.u32();
  m->end_index = r.u32();
  return r.done() && is_valid(*m);
}

void write_body(const CodesMsg& m, ByteWriter& w) {
  w.u32(m.first_index);
  w.u8(m.count);
  for (uint8_t i = 0; i < (m.count + 1) / 2; ++i) {
    w.u8(m.packed[i]);
  }
}

bool read_body(ByteReader& r, CodesMsg* m) {
  m->first_index = r.u32();
  m->count = r.u8();
  if (!r.ok()) {
    return false;
  }
  const size_t bytes = r.remaining();
  if (m->count == 0 || m->count > kMaxCodesPerFrame) {
    r.skip(bytes);  // the length is fine as far as it can be told; the count is not
    return false;
  }
  if (bytes != static_cast<size_t>((m->count + 1) / 2)) {
    r.skip(bytes + 1);  // makes done() false: a length error
    return false;
  }
  // One copy, not a checked read per byte: this runs for every CODES frame on the AVR.
  memcpy(m->packed, r.here(), bytes);
  r.skip(bytes);
  return r.done() && is_valid(*m);
}

void write_body(const HelloMsg& m, ByteWriter& w) {
  w.u8(m.protocol_version);
  w.u8(m.firmware_major);
  w.u8(m.firmware_minor);
  w.u8(m.firmware_patch);
  w.u32(m.session_id);
  w.u16(m.queue_capacity);
  w.u16(m.counts_per_step);
  w.u16(m.step_um);
  w.u8(m.max_codes_per_frame);
  write_enum(w, m.reset_cause);
  w.u32(m.previous_session_id);
  w.u32(m.previous_done_index);
}

bool read_body(ByteReader& r, HelloMsg* m) {
  m->protocol_version = r.u8();
  m->firmware_major = r.u8();
  m->firmware_minor = r.u8();
  m->firmware_patch = r.u8();
  m->session_id = r.u32();
  m->queue_capacity = r.u16();
  m->counts_per_step = r.u16();
  m->step_um = r.u16();
  m->max_codes_per_frame = r.u8();
  m->reset_cause = read_enum<ResetCause>(r);
  m->previous_session_id = r.u32();
  m->previous_done_index = r.u32();
  return r.done() && is_valid(*m);
}

void write_body(const AckMsg& m, ByteWriter& w) {
  w.u32(m.session_id);
  w.u8(m.acked_seq);
  write_enum(w, m.state);
  w.u32(m.next_index);
  w.u32(m.done_index);
  w.u16(m.credit);
}

bool read_body(ByteReader& r, AckMsg* m) {
  m->session_id = r.u32();
  m->acked_seq = r.u8();
  m->state = read_enum<ControllerState>(r);
  m->next_index = r.u32();
  m->done_index = r.u32();
  m->credit = r.u16();
  return r.done() && is_valid(*m);
}

void write_body(const NakMsg& m, ByteWriter& w) {
  w.u32(m.session_id);
  w.u8(m.rejected_seq);
  write_enum(w, m.reason);
  w.u32(m.next_index);
}

bool read_body(ByteReader& r, NakMsg* m) {
  m->session_id = r.u32();
  m->rejected_seq = r.u8();
  m->reason = read_enum<NakReason>(r);
  m->next_index = r.u32();
  return r.done() && is_valid(*m);
}

void write_body(const StatusMsg& m, ByteWriter& w) {
  w.u32(m.session_id);
  write_enum(w, m.state);
  write_enum(w, m.fault);
  write_enum(w, m.internal_fault);
  write_enum(w, m.hold_reason);
  w.u32(m.done_index);
  w.u32(m.next_index);
  w.u32(m.end_index);
  w.i32(m.position_x_steps);
  w.i32(m.position_y_steps);
  w.i32(m.encoder_x);
  w.i32(m.encoder_y);
  w.u16(m.queue_used);
  w.u16(m.underruns);
  w.u16(m.link.frames_ok);
  w.u16(m.link.crc_errors);
  w.u16(m.link.framing_errors);
  w.u16(m.link.duplicates);
  w.u16(m.link.naks_sent);
  w.u16(m.link.uart_overruns);
  w.u16(m.link.uart_frame_errors);
}

bool read_body(ByteReader& r, StatusMsg* m) {
  m->session_id = r.u32();
  m->state = read_enum<ControllerState>(r);
  m->fault = read_enum<FaultCode>(r);
  m->internal_fault = read_enum<InternalFault>(r);
  m->hold_reason = read_enum<HoldReason>(r);
  m->done_index = r.u32();
  m->next_index = r.u32();
  m->end_index = r.u32();
  m->position_x_steps = r.i32();
  m->position_y_steps = r.i32();
  m->encoder_x = r.i32();
  m->encoder_y = r.i32();
  m->queue_used = r.u16();
  m->underruns = r.u16();
  m->link.frames_ok = r.u16();
  m->link.crc_errors = r.u16();
  m->link.framing_errors = r.u16();
  m->link.duplicates = r.u16();
  m->link.naks_sent = r.u16();
  m->link.uart_overruns = r.u16();
  m->link.uart_frame_errors = r.u16();
  return r.done() && is_valid(*m);
}

}  // namespace autoseal
