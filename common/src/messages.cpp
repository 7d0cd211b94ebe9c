#include "autoseal/messages.h"
#include "autoseal/message_layout.h"

#include <stddef.h>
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

// A packed body (above) in one copy: a length error as the field-by-field read would find it
// (done() false), else the fields' check.
template <typename Message>
bool read_packed(ByteReader& r, Message* m) {
  if (r.remaining() != sizeof *m) {
    r.skip(r.remaining() + 1);  // makes done() false: a length error
    return false;
  }
  memcpy(m, r.here(), sizeof *m);
  r.skip(sizeof *m);
  return is_valid(*m);
}

#ifdef __AVR__
// The image relies on these: one copy per reply body, and per body of START, MOVE_TO and JOG
// (the host's messages with more than one field that it decodes with read_body).
static_assert(PackedBody<HelloMsg>::value && PackedBody<SettingMsg>::value &&
                  PackedBody<AckMsg>::value && PackedBody<NakMsg>::value &&
                  PackedBody<StatusMsg>::value && PackedBody<StartMsg>::value &&
                  PackedBody<MoveToMsg>::value && PackedBody<JogMsg>::value,
              "a message's fields are not in wire order");
#endif

}  // namespace

bool is_host_message(uint8_t type) {
  return type >= static_cast<uint8_t>(MessageType::kConnect) &&
         type <= static_cast<uint8_t>(MessageType::kSaveSettings);
}

bool is_controller_message(uint8_t type) {
  return type >= static_cast<uint8_t>(MessageType::kHello) &&
         type <= static_cast<uint8_t>(MessageType::kSetting);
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
    case MessageType::kHome: return "HOME";
    case MessageType::kMoveTo: return "MOVE_TO";
    case MessageType::kJog: return "JOG";
    case MessageType::kGetSetting: return "GET_SETTING";
    case MessageType::kSetSetting: return "SET_SETTING";
    case MessageType::kSaveSettings: return "SAVE_SETTINGS";
    case MessageType::kHello: return "HELLO";
    case MessageType::kAck: return "ACK";
    case MessageType::kNak: return "NAK";
    case MessageType::kStatus: return "STATUS";
    case MessageType::kSetting: return "SETTING";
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
    case ControllerState::kHoming: return "HOMING";
    case ControllerState::kMoving: return "MOVING";
    case ControllerState::kJogging: return "JOGGING";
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
    case FaultCode::kHomingFailed: return "homing failed";
    case FaultCode::kSoftLimit: return "soft limit: a code would leave the travel";
    case FaultCode::kLimit: return "limit switch pressed";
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

const char* limit_switch_name(LimitSwitchId s) {
  switch (s) {
    case LimitSwitchId::kXMin: return "X-min";
    case LimitSwitchId::kXMax: return "X-max";
    case LimitSwitchId::kYMin: return "Y-min";
    case LimitSwitchId::kYMax: return "Y-max";
  }
  return "unknown switch";
}

const char* homing_failure_name(HomingFailure failure) {
  switch (failure) {
    case HomingFailure::kNone: return "none";
    case HomingFailure::kXNotFound:
      return "homing failed: X-min switch not found within the travel plus the margin";
    case HomingFailure::kXStuck: return "homing failed: X-min switch did not release";
    case HomingFailure::kYNotFound:
      return "homing failed: Y-min switch not found within the travel plus the margin";
    case HomingFailure::kYStuck: return "homing failed: Y-min switch did not release";
  }
  return "homing failed: unknown reason";
}

namespace {

const char* limit_fault_name(uint8_t detail) {
  switch (static_cast<LimitSwitchId>(detail)) {
    case LimitSwitchId::kXMin: return "limit switch X-min pressed";
    case LimitSwitchId::kXMax: return "limit switch X-max pressed";
    case LimitSwitchId::kYMin: return "limit switch Y-min pressed";
    case LimitSwitchId::kYMax: return "limit switch Y-max pressed";
  }
  return "limit switch pressed";
}

}  // namespace

const char* fault_description(FaultCode fault, InternalFault reason, uint8_t detail) {
  if (fault == FaultCode::kInternal && reason != InternalFault::kNone) {
    return internal_fault_name(reason);
  }
  if (fault == FaultCode::kHomingFailed && detail != 0 && detail < kHomingFailureCount) {
    return homing_failure_name(static_cast<HomingFailure>(detail));
  }
  if (fault == FaultCode::kLimit && detail < kLimitSwitchIdCount) {
    return limit_fault_name(detail);
  }
  return fault_code_name(fault);
}

bool fault_detail_valid(FaultCode fault, uint8_t detail) {
  switch (fault) {
    case FaultCode::kHomingFailed: return detail != 0 && detail < kHomingFailureCount;
    case FaultCode::kLimit: return detail < kLimitSwitchIdCount;
    default: return detail == 0;
  }
}

const char* job_end_name(JobEnd end) {
  switch (end) {
    case JobEnd::kNone: return "none";
    case JobEnd::kCompleted: return "completed";
    case JobEnd::kHostAbort: return "aborted by host";
    case JobEnd::kOperatorAbort: return "aborted by the operator's abort button";
    case JobEnd::kFault: return "ended by a fault";
  }
  return "unknown";
}

const char* settings_origin_name(SettingsOrigin origin) {
  switch (origin) {
    case SettingsOrigin::kStored: return "stored in EEPROM";
    case SettingsOrigin::kDefaultsBlank: return "defaults (EEPROM blank)";
    case SettingsOrigin::kDefaultsCorrupt: return "defaults (EEPROM corrupt or of another version)";
  }
  return "unknown";
}

const char* hold_reason_name(HoldReason reason) {
  switch (reason) {
    case HoldReason::kNone: return "none";
    case HoldReason::kHostPause: return "paused by host";
    case HoldReason::kLinkLost: return "link lost";
    case HoldReason::kOperator: return "feed hold button";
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
    case NakReason::kNotHomed: return "not homed";
    case NakReason::kOutsideTravel: return "outside the travel";
    case NakReason::kNotAtStart: return "carriage not at the job's start";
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

bool is_valid(const HomeMsg& m) { return m.axes != 0 && (m.axes & ~(kHomeX | kHomeY)) == 0; }
bool is_valid(const MoveToMsg&) { return true; }
bool is_valid(const JogMsg& m) { return m.continuous <= 1; }
bool is_valid(const GetSettingMsg&) { return true; }
bool is_valid(const SetSettingMsg&) { return true; }
bool is_valid(const SaveSettingsMsg&) { return true; }

bool is_valid(const SettingMsg& m) { return m.id < m.settings_count; }

namespace {

// CODES's fields: a count in 1..kMaxCodesPerFrame, indices that do not wrap, every code valid
// and the pad nibble of an odd count zero.
bool codes_valid(uint32_t first_index, uint8_t count, const uint8_t* packed) {
  if (count == 0 || count > kMaxCodesPerFrame) {
    return false;
  }
  if (first_index > UINT32_MAX - count) {
    return false;
  }
  // A byte at a time (two codes): this runs for every CODES frame on the AVR.
  const uint8_t full_bytes = static_cast<uint8_t>(count / 2);
  for (uint8_t i = 0; i < full_bytes; ++i) {
    const uint8_t byte = packed[i];
    if (!is_direction_code(static_cast<uint8_t>(byte >> 4)) ||
        !is_direction_code(static_cast<uint8_t>(byte & 0x0F))) {
      return false;
    }
  }
  if (count % 2 == 0) {
    return true;
  }
  const uint8_t last = packed[full_bytes];
  return is_direction_code(static_cast<uint8_t>(last >> 4)) && (last & 0x0F) == 0;
}

}  // namespace

bool is_valid(const CodesMsg& m) { return codes_valid(m.first_index, m.count, m.packed); }

DecodeResult decode_codes(const uint8_t* body, size_t body_size, CodesView* out) {
  if (body_size < kCodesHeaderSize) {
    return DecodeResult::kBadLength;
  }
  out->first_index = static_cast<uint32_t>(body[0]) | static_cast<uint32_t>(body[1]) << 8 |
                     static_cast<uint32_t>(body[2]) << 16 | static_cast<uint32_t>(body[3]) << 24;
  out->count = body[4];
  out->packed = body + kCodesHeaderSize;
  if (out->count == 0 || out->count > kMaxCodesPerFrame) {
    return DecodeResult::kBadField;  // the length is fine as far as it can be told; the count is not
  }
  if (body_size - kCodesHeaderSize != static_cast<size_t>((out->count + 1) / 2)) {
    return DecodeResult::kBadLength;
  }
  return codes_valid(out->first_index, out->count, out->packed) ? DecodeResult::kOk
                                                                : DecodeResult::kBadField;
}

bool is_valid(const HelloMsg& m) {
  return m.session_id != 0 && m.queue_capacity != 0 && m.counts_per_step != 0 &&
         m.step_um != 0 && m.max_codes_per_frame != 0 &&
         m.max_codes_per_frame <= kMaxCodesPerFrame &&
         below(static_cast<uint8_t>(m.reset_cause), kResetCauseCount) &&
         (m.previous_session_id != 0 || m.previous_done_index == 0) &&
         m.previous_session_id != m.session_id && m.settings_count != 0 &&
         below(static_cast<uint8_t>(m.settings_origin), kSettingsOriginCount);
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
         (m.state == ControllerState::kFault) == (m.fault != FaultCode::kNone) &&
         fault_detail_valid(m.fault, m.fault_detail) && (m.flags & ~kFlagsDefined) == 0 &&
         below(static_cast<uint8_t>(m.settings_origin), kSettingsOriginCount) &&
         below(static_cast<uint8_t>(m.job_end), kJobEndCount);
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
void write_body(const SaveSettingsMsg&, ByteWriter&) {}
bool read_body(ByteReader& r, SaveSettingsMsg*) { return read_empty(r); }

void write_body(const StartMsg& m, ByteWriter& w) {
  w.u32(m.first_index);
  w.u32(m.end_index);
  w.i32(m.start_x_steps);
  w.i32(m.start_y_steps);
}

bool read_body(ByteReader& r, StartMsg* m) {
  if (PackedBody<StartMsg>::value) return read_packed(r, m);
  m->first_index = r.u32();
  m->end_index = r.u32();
  m->start_x_steps = r.i32();
  m->start_y_steps = r.i32();
  return r.done() && is_valid(*m);
}

void write_body(const HomeMsg& m, ByteWriter& w) { w.u8(m.axes); }

bool read_body(ByteReader& r, HomeMsg* m) {
  m->axes = r.u8();
  return r.done() && is_valid(*m);
}

void write_body(const MoveToMsg& m, ByteWriter& w) {
  w.i32(m.x_counts);
  w.i32(m.y_counts);
  w.u32(m.speed_um_s);
}

bool read_body(ByteReader& r, MoveToMsg* m) {
  if (PackedBody<MoveToMsg>::value) return read_packed(r, m);
  m->x_counts = r.i32();
  m->y_counts = r.i32();
  m->speed_um_s = r.u32();
  return r.done() && is_valid(*m);
}

void write_body(const JogMsg& m, ByteWriter& w) {
  w.i32(m.dx_counts);
  w.i32(m.dy_counts);
  w.u32(m.speed_um_s);
  w.u8(m.continuous);
}

bool read_body(ByteReader& r, JogMsg* m) {
  if (PackedBody<JogMsg>::value) return read_packed(r, m);
  m->dx_counts = r.i32();
  m->dy_counts = r.i32();
  m->speed_um_s = r.u32();
  m->continuous = r.u8();
  return r.done() && is_valid(*m);
}

void write_body(const GetSettingMsg& m, ByteWriter& w) { w.u8(m.id); }

bool read_body(ByteReader& r, GetSettingMsg* m) {
  m->id = r.u8();
  return r.done() && is_valid(*m);
}

void write_body(const SetSettingMsg& m, ByteWriter& w) {
  w.u8(m.id);
  w.i32(m.value);
}

bool read_body(ByteReader& r, SetSettingMsg* m) {
  m->id = r.u8();
  m->value = r.i32();
  return r.done() && is_valid(*m);
}

void write_body(const SettingMsg& m, ByteWriter& w) {
  if (PackedBody<SettingMsg>::value) {
    w.bytes(&m, sizeof m);
    return;
  }
  w.u8(m.request_seq);
  w.u8(m.id);
  w.u8(m.settings_count);
  w.i32(m.value);
}

bool read_body(ByteReader& r, SettingMsg* m) {
  m->request_seq = r.u8();
  m->id = r.u8();
  m->settings_count = r.u8();
  m->value = r.i32();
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
  CodesView codes;
  const size_t size = r.remaining();
  const DecodeResult result = decode_codes(r.here(), size, &codes);
  // done() false for a length error (decode_message's kBadLength), true for a bad field.
  r.skip(result == DecodeResult::kBadLength ? size + 1 : size);
  if (result != DecodeResult::kOk) {
    return false;
  }
  m->first_index = codes.first_index;
  m->count = codes.count;
  memcpy(m->packed, codes.packed, (codes.count + 1u) / 2);
  return true;
}

void write_body(const HelloMsg& m, ByteWriter& w) {
  if (PackedBody<HelloMsg>::value) {
    w.bytes(&m, sizeof m);
    return;
  }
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
  w.u16(m.travel_x_mm);
  w.u16(m.travel_y_mm);
  w.u16(m.homing_seek_mm_s);
  w.u16(m.homing_feed_mm_s);
  w.u16(m.homing_pulloff_um);
  w.u8(m.settings_count);
  write_enum(w, m.settings_origin);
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
  m->travel_x_mm = r.u16();
  m->travel_y_mm = r.u16();
  m->homing_seek_mm_s = r.u16();
  m->homing_feed_mm_s = r.u16();
  m->homing_pulloff_um = r.u16();
  m->settings_count = r.u8();
  m->settings_origin = read_enum<SettingsOrigin>(r);
  return r.done() && is_valid(*m);
}

void write_body(const AckMsg& m, ByteWriter& w) {
  if (PackedBody<AckMsg>::value) {
    w.bytes(&m, sizeof m);
    return;
  }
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
  if (PackedBody<NakMsg>::value) {
    w.bytes(&m, sizeof m);
    return;
  }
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
  if (PackedBody<StatusMsg>::value) {
    w.bytes(&m, sizeof m);
    return;
  }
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
  w.i32(m.machine_x_counts);
  w.i32(m.machine_y_counts);
  w.u8(m.fault_detail);
  w.u8(m.inputs);
  w.u8(m.flags);
  write_enum(w, m.settings_origin);
  write_enum(w, m.job_end);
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
  m->machine_x_counts = r.i32();
  m->machine_y_counts = r.i32();
  m->fault_detail = r.u8();
  m->inputs = r.u8();
  m->flags = r.u8();
  m->settings_origin = read_enum<SettingsOrigin>(r);
  m->job_end = read_enum<JobEnd>(r);
  return r.done() && is_valid(*m);
}

}  // namespace autoseal
