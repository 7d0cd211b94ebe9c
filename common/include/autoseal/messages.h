// Every protocol message, defined once for the host and the firmware: its type byte, its fields,
// their limits, and bounds-checked encode/decode. The byte layouts are in docs/protocol.md.
#ifndef AUTOSEAL_MESSAGES_H
#define AUTOSEAL_MESSAGES_H

#include <stddef.h>
#include <stdint.h>

#include "autoseal/byte_order.h"
#include "autoseal/direction_code.h"
#include "autoseal/frame.h"

namespace autoseal {

// 3: machine coordinates: HOME, MOVE_TO, JOG and the settings messages; START carries the job's
// start point; HELLO the travel and homing settings; STATUS the machine position, homed, the
// switches, buttons and outputs, the fault's detail and how the last job ended.
constexpr uint8_t kProtocolVersion = 3;

// Body sizes in bytes, one per message (the layouts in docs/protocol.md; messages_test checks
// every encoded body against them). CONNECT, PAUSE, RESUME, ABORT, HEARTBEAT, CLEAR_FAULT and
// GET_STATUS have no body.
constexpr size_t kEmptyBodySize = 0;
constexpr size_t kStartBodySize = 16;
constexpr size_t kHomeBodySize = 1;
constexpr size_t kMoveToBodySize = 12;
constexpr size_t kJogBodySize = 13;
constexpr size_t kGetSettingBodySize = 1;
constexpr size_t kSetSettingBodySize = 5;
constexpr size_t kHelloBodySize = 36;
constexpr size_t kAckBodySize = 16;
constexpr size_t kNakBodySize = 10;
constexpr size_t kSettingBodySize = 7;
constexpr size_t kStatusBodySize = 67;
// The largest reply: what the controller reserves TX room for.
constexpr size_t kMaxControllerBodySize = kStatusBodySize;
static_assert(kHelloBodySize <= kMaxControllerBodySize && kAckBodySize <= kMaxControllerBodySize &&
                  kNakBodySize <= kMaxControllerBodySize && kSettingBodySize <= kMaxControllerBodySize,
              "STATUS is the largest controller message");
static_assert(kMaxControllerBodySize <= kMaxBodySize, "every reply fits one frame");

// Codes per CODES frame: body = 4 (index) + 1 (count) + count / 2 rounded up.
constexpr uint8_t kMaxCodesPerFrame = 240;
constexpr size_t kCodesHeaderSize = 5;
static_assert(kCodesHeaderSize + (kMaxCodesPerFrame + 1) / 2 <= kMaxBodySize,
              "CODES must fit one frame");

enum class MessageType : uint8_t {
  // host -> controller
  kConnect = 0x01,     // ask for HELLO (a board that did not reset on open)
  kStart = 0x02,
  kCodes = 0x03,
  kPause = 0x04,
  kResume = 0x05,
  kAbort = 0x06,
  kHeartbeat = 0x07,
  kClearFault = 0x08,
  kGetStatus = 0x09,
  kHome = 0x0A,          // find the home switches and set machine zero
  kMoveTo = 0x0B,        // travel move to a machine position, valve closed, nozzle up
  kJog = 0x0C,           // a relative or continuous (dead-man) jog
  kGetSetting = 0x0D,    // answered with SETTING
  kSetSetting = 0x0E,    // changes a setting in RAM (range-checked)
  kSaveSettings = 0x0F,  // writes the settings to EEPROM
  // controller -> host
  kHello = 0x81,
  kAck = 0x82,
  kNak = 0x83,
  kStatus = 0x84,
  kSetting = 0x85,
};

bool is_host_message(uint8_t type);
bool is_controller_message(uint8_t type);
const char* message_type_name(uint8_t type);  // "UNKNOWN" for an undefined type

enum class ControllerState : uint8_t {
  kIdle = 0,      // motors off; waits for START
  kRunning = 1,   // executing codes
  kStopping = 2,  // decelerating to a stop (PAUSE or link lost), then kHold
  kHold = 3,      // position held, queue kept; RESUME continues
  kFault = 4,     // motors off, latched until CLEAR_FAULT
  kHoming = 5,    // HOME: seeking, backing off, approaching and pulling off the min switches
  kMoving = 6,    // MOVE_TO: a travel move
  kJogging = 7,   // JOG: a relative move or a continuous jog
};
constexpr uint8_t kControllerStateCount = 8;
const char* controller_state_name(ControllerState state);

enum class FaultCode : uint8_t {
  kNone = 0,
  kEmergencyStop = 1,
  kStallX = 2,
  kStallY = 3,
  kFollowingErrorX = 4,
  kFollowingErrorY = 5,
  kInternal = 6,  // a firmware invariant broke (a bug): motors off, reported
  kHomingFailed = 7,  // fault_detail: a HomingFailure (which axis, what went wrong)
  kSoftLimit = 8,     // a job's code would leave the travel; done_index is that code
  kLimit = 9,         // a limit switch pressed while moving toward it; fault_detail: the switch
};
constexpr uint8_t kFaultCodeCount = 10;
const char* fault_code_name(FaultCode fault);

// Which firmware invariant broke, for FaultCode::kInternal (kNone with every other fault): one
// value per place in the core that raises it.
enum class InternalFault : uint8_t {
  kNone = 0,
  kReplyUnencodable = 1,      // a reply failed its own validity check or did not encode
  kTxRingFull = 2,            // a reply found no room in the TX ring although room was checked
  kReferenceOutsideQueue = 3, // the path reference's index left [done_index, next_index]
  kCompletionMismatch = 4,    // completed codes did not add up to the target they reached
};
constexpr uint8_t kInternalFaultCount = 5;
// "internal: <what broke>", or "none" for kNone.
const char* internal_fault_name(InternalFault reason);

// The four limit switches, normally closed to ground (a broken wire reads as pressed); the min
// switches are also the home switches. The value is the switch's bit in StatusMsg::inputs.
enum class LimitSwitchId : uint8_t { kXMin = 0, kXMax = 1, kYMin = 2, kYMax = 3 };
constexpr uint8_t kLimitSwitchIdCount = 4;
const char* limit_switch_name(LimitSwitchId s);  // "X-min", ...

// FAULT(HOMING_FAILED)'s detail: the axis and what went wrong.
enum class HomingFailure : uint8_t {
  kNone = 0,
  kXNotFound = 1,   // the X-min switch did not trip within the travel plus the margin
  kXStuck = 2,      // the X-min switch did not release when backing off
  kYNotFound = 3,
  kYStuck = 4,
};
constexpr uint8_t kHomingFailureCount = 5;
const char* homing_failure_name(HomingFailure failure);

// The fault in words, the detail included ("internal: ...", "limit switch X-max pressed",
// "homing failed: ..."): what a user is shown. `detail` is StatusMsg::fault_detail.
const char* fault_description(FaultCode fault, InternalFault reason, uint8_t detail = 0);
// Whether `detail` fits `fault` (0 for faults without one).
bool fault_detail_valid(FaultCode fault, uint8_t detail);

enum class HoldReason : uint8_t {
  kNone = 0,
  kHostPause = 1,
  kLinkLost = 2,
  kOperator = 3,  // the board's feed-hold button
};
constexpr uint8_t kHoldReasonCount = 4;

// How the last job ended (StatusMsg::job_end); kNone before the first job ends.
enum class JobEnd : uint8_t {
  kNone = 0,
  kCompleted = 1,
  kHostAbort = 2,
  kOperatorAbort = 3,  // the board's abort button
  kFault = 4,
};
constexpr uint8_t kJobEndCount = 5;
const char* job_end_name(JobEnd end);

// Where the settings in use came from.
enum class SettingsOrigin : uint8_t {
  kStored = 0,          // the EEPROM's, valid (version and CRC)
  kDefaultsBlank = 1,   // the EEPROM held none: the image's defaults
  kDefaultsCorrupt = 2, // the EEPROM's failed its CRC or is of another version: defaults
};
constexpr uint8_t kSettingsOriginCount = 3;
const char* settings_origin_name(SettingsOrigin origin);

// StatusMsg::inputs: bits 0..3 the limit switches pressed (LimitSwitchId), then the operator
// buttons (debounced) and the e-stop.
constexpr uint8_t kInputCycleStart = 1u << 4;  // cycle start / resume
constexpr uint8_t kInputFeedHold = 1u << 5;
constexpr uint8_t kInputAbort = 1u << 6;
constexpr uint8_t kInputEstop = 1u << 7;
constexpr uint8_t limit_switch_bit(LimitSwitchId s) { return static_cast<uint8_t>(1u << static_cast<uint8_t>(s)); }
// StatusMsg::flags.
constexpr uint8_t kFlagHomed = 1u << 0;
constexpr uint8_t kFlagValveOpen = 1u << 1;
constexpr uint8_t kFlagNozzleDown = 1u << 2;
constexpr uint8_t kFlagSettingsUnsaved = 1u << 3;  // changed since loaded or saved
constexpr uint8_t kFlagSettingsSaving = 1u << 4;   // an EEPROM write is under way
constexpr uint8_t kFlagsDefined = 0x1F;
const char* hold_reason_name(HoldReason reason);

enum class NakReason : uint8_t {
  kCorruptFrame = 1,  // bad COBS, CRC or length: seq unknown, so rejected_seq is 0
  kUnknownType = 2,
  kBadLength = 3,     // the body's size does not fit the type
  kBadField = 4,      // a field out of range (e.g. a code nibble above 8)
  kGap = 5,           // CODES starting after next_index: something was lost, resend from there
  kQueueFull = 6,     // CODES with no room at all: wait for credit
  kBadState = 7,      // not allowed in the current state (e.g. CODES before START)
  kNotHomed = 8,      // START, MOVE_TO or a fast JOG before HOME
  kOutsideTravel = 9, // MOVE_TO, a relative JOG or START's point outside the soft limits
  kNotAtStart = 10,   // START while the carriage is not at the job's start point
};
constexpr uint8_t kNakReasonCount = 11;
const char* nak_reason_name(NakReason reason);

enum class ResetCause : uint8_t {
  kUnknown = 0,
  kPowerOn = 1,
  kExternal = 2,  // reset pin, e.g. DTR when the port opened
  kBrownOut = 3,
  kWatchdog = 4,
  kSimulated = 5,  // sealsim's injected reset, or its start
};
constexpr uint8_t kResetCauseCount = 6;
const char* reset_cause_name(ResetCause cause);

// --- host -> controller ------------------------------------------------------------------

struct ConnectMsg {
  static constexpr MessageType kType = MessageType::kConnect;
};
struct PauseMsg {
  static constexpr MessageType kType = MessageType::kPause;
};
struct ResumeMsg {
  static constexpr MessageType kType = MessageType::kResume;
};
struct AbortMsg {
  static constexpr MessageType kType = MessageType::kAbort;
};
struct HeartbeatMsg {
  static constexpr MessageType kType = MessageType::kHeartbeat;
};
struct ClearFaultMsg {
  static constexpr MessageType kType = MessageType::kClearFault;
};
struct GetStatusMsg {
  static constexpr MessageType kType = MessageType::kGetStatus;
};

// A job of codes [first_index, end_index). first_index > 0 resumes a job part way. The start
// point is where code first_index begins, in lattice steps from machine zero: the controller
// refuses the job unless homed and the carriage is there within the completion tolerance.
struct StartMsg {
  static constexpr MessageType kType = MessageType::kStart;
  uint32_t first_index;
  uint32_t end_index;
  int32_t start_x_steps;
  int32_t start_y_steps;
};

// Homes the axes in `axes` (kHomeX | kHomeY; both: Y first, then X).
constexpr uint8_t kHomeX = 1u << 0;
constexpr uint8_t kHomeY = 1u << 1;
struct HomeMsg {
  static constexpr MessageType kType = MessageType::kHome;
  uint8_t axes;
};

// A straight travel move to a machine position (encoder counts from machine zero), valve
// closed, nozzle up, at speed_um_s (0: the travel_speed setting). Needs homed; refused outside
// the travel.
struct MoveToMsg {
  static constexpr MessageType kType = MessageType::kMoveTo;
  int32_t x_counts;
  int32_t y_counts;
  uint32_t speed_um_s;
};

// A jog, valve closed, nozzle up. Relative (continuous 0): by (dx, dy) counts. Continuous (1):
// along the direction (dx, dy) until the soft limit, braking kJogDeadManMs after the last JOG
// that refreshed it (the same direction and speed) and at rest within kJogStopMs of it. dx = dy
// = 0 stops any jog. speed_um_s 0: the travel_speed setting. Before homing only at most the
// jog_unhomed_speed setting.
struct JogMsg {
  static constexpr MessageType kType = MessageType::kJog;
  int32_t dx_counts;
  int32_t dy_counts;
  uint32_t speed_um_s;
  uint8_t continuous;
};
constexpr uint16_t kJogDeadManMs = 200;
constexpr uint16_t kJogStopMs = 300;

// Settings are numbered in the order of AUTOSEAL_CONTROLLER_PARAMS (controller_params.h).
struct GetSettingMsg {
  static constexpr MessageType kType = MessageType::kGetSetting;
  uint8_t id;
};
struct SetSettingMsg {
  static constexpr MessageType kType = MessageType::kSetSetting;
  uint8_t id;
  int32_t value;
};
struct SaveSettingsMsg {
  static constexpr MessageType kType = MessageType::kSaveSettings;
};

// `count` codes with absolute indices first_index .. first_index + count - 1, two per byte, the
// first in the high nibble; an odd count pads the last low nibble with 0.
struct CodesMsg {
  static constexpr MessageType kType = MessageType::kCodes;
  uint32_t first_index;
  uint8_t count;
  uint8_t packed[(kMaxCodesPerFrame + 1) / 2];

  DirectionCode code_at(uint8_t i) const {
    const uint8_t byte = packed[i / 2];
    return direction_code_from_value((i % 2 == 0) ? static_cast<uint8_t>(byte >> 4)
                                                  : static_cast<uint8_t>(byte & 0x0F));
  }
  // Appends one code; false when the frame is full.
  bool push(DirectionCode code);
};

// --- controller -> host ------------------------------------------------------------------

struct HelloMsg {
  static constexpr MessageType kType = MessageType::kHello;
  uint8_t protocol_version;
  uint8_t firmware_major;
  uint8_t firmware_minor;
  uint8_t firmware_patch;
  uint32_t session_id;        // new at every boot; never 0
  uint16_t queue_capacity;    // codes the controller can hold
  uint16_t counts_per_step;   // encoder counts (x4) per lattice step on each axis
  uint16_t step_um;           // lattice step in micrometres
  uint8_t max_codes_per_frame;
  ResetCause reset_cause;
  // How far the session before this boot got, when the reset kept RAM (watchdog, reset pin, a
  // firmware-requested restart; not power-on or brown-out): every code below
  // previous_done_index had been executed. 0 and 0 when unknown.
  uint32_t previous_session_id;
  uint32_t previous_done_index;
  // The machine: its travel and how it homes (settings; SETTING has every one).
  uint16_t travel_x_mm;
  uint16_t travel_y_mm;
  uint16_t homing_seek_mm_s;
  uint16_t homing_feed_mm_s;
  uint16_t homing_pulloff_um;
  uint8_t settings_count;  // settings ids are 0 .. settings_count - 1
  SettingsOrigin settings_origin;
};

// The answer to GET_SETTING: setting `id`'s value in use.
struct SettingMsg {
  static constexpr MessageType kType = MessageType::kSetting;
  uint8_t request_seq;  // seq of the GET_SETTING this answers
  uint8_t id;
  uint8_t settings_count;
  int32_t value;
};

// Sent for every accepted host frame. Cumulative: every code below next_index is queued or done.
struct AckMsg {
  static constexpr MessageType kType = MessageType::kAck;
  uint32_t session_id;
  uint8_t acked_seq;  // seq of the frame this answers
  ControllerState state;
  uint32_t next_index;  // next code index the controller expects
  uint32_t done_index;  // codes below this index have been executed
  uint16_t credit;      // free queue slots: codes the host may send beyond next_index
};

struct NakMsg {
  static constexpr MessageType kType = MessageType::kNak;
  uint32_t session_id;
  uint8_t rejected_seq;
  NakReason reason;
  uint32_t next_index;
};

struct LinkCounters {
  uint16_t frames_ok;
  uint16_t crc_errors;      // kBadCrc
  uint16_t framing_errors;  // kBadCobs, kTooLong, kTooShort, kBadLength
  uint16_t duplicates;      // CODES frames (or parts) already held, and repeated commands
  uint16_t naks_sent;
  // The board's UART receiver since boot: bytes lost to an overrun (the hardware's or a full RX
  // ring) and bytes with a frame error (bad stop bit: wrong baud rate or line noise).
  uint16_t uart_overruns;
  uint16_t uart_frame_errors;
};

struct StatusMsg {
  static constexpr MessageType kType = MessageType::kStatus;
  uint32_t session_id;
  ControllerState state;
  FaultCode fault;
  InternalFault internal_fault;  // kNone unless fault is kInternal
  HoldReason hold_reason;
  uint32_t done_index;
  uint32_t next_index;
  uint32_t end_index;
  int32_t position_x_steps;  // the job's last lattice point reached, steps from machine zero
  int32_t position_y_steps;
  int32_t encoder_x;  // raw x4 encoder counts
  int32_t encoder_y;
  uint16_t queue_used;
  uint16_t underruns;  // times the queue ran dry during a job after its first code
  LinkCounters link;
  // Machine coordinates: encoder counts from machine zero (from the power-up position until
  // homed; kFlagHomed says which).
  int32_t machine_x_counts;
  int32_t machine_y_counts;
  uint8_t fault_detail;  // the switch of kLimit, the HomingFailure of kHomingFailed, else 0
  uint8_t inputs;        // kInput* bits and limit_switch_bit()
  uint8_t flags;         // kFlag* bits
  SettingsOrigin settings_origin;
  JobEnd job_end;
};

// Checks every field against its limits; encode and decode both use it.
bool is_valid(const ConnectMsg&);
bool is_valid(const PauseMsg&);
bool is_valid(const ResumeMsg&);
bool is_valid(const AbortMsg&);
bool is_valid(const HeartbeatMsg&);
bool is_valid(const ClearFaultMsg&);
bool is_valid(const GetStatusMsg&);
bool is_valid(const StartMsg& m);
bool is_valid(const CodesMsg& m);
bool is_valid(const HomeMsg& m);
bool is_valid(const MoveToMsg& m);
bool is_valid(const JogMsg& m);
bool is_valid(const GetSettingMsg& m);
bool is_valid(const SetSettingMsg& m);
bool is_valid(const SaveSettingsMsg&);
bool is_valid(const HelloMsg& m);
bool is_valid(const AckMsg& m);
bool is_valid(const NakMsg& m);
bool is_valid(const StatusMsg& m);
bool is_valid(const SettingMsg& m);

// Body writers and readers. A reader returns false for a wrong size or an out-of-range field.
void write_body(const ConnectMsg&, ByteWriter&);
void write_body(const PauseMsg&, ByteWriter&);
void write_body(const ResumeMsg&, ByteWriter&);
void write_body(const AbortMsg&, ByteWriter&);
void write_body(const HeartbeatMsg&, ByteWriter&);
void write_body(const ClearFaultMsg&, ByteWriter&);
void write_body(const GetStatusMsg&, ByteWriter&);
void write_body(const StartMsg& m, ByteWriter& w);
void write_body(const CodesMsg& m, ByteWriter& w);
void write_body(const HomeMsg& m, ByteWriter& w);
void write_body(const MoveToMsg& m, ByteWriter& w);
void write_body(const JogMsg& m, ByteWriter& w);
void write_body(const GetSettingMsg& m, ByteWriter& w);
void write_body(const SetSettingMsg& m, ByteWriter& w);
void write_body(const SaveSettingsMsg&, ByteWriter&);
void write_body(const HelloMsg& m, ByteWriter& w);
void write_body(const AckMsg& m, ByteWriter& w);
void write_body(const NakMsg& m, ByteWriter& w);
void write_body(const StatusMsg& m, ByteWriter& w);
void write_body(const SettingMsg& m, ByteWriter& w);

bool read_body(ByteReader& r, ConnectMsg* m);
bool read_body(ByteReader& r, PauseMsg* m);
bool read_body(ByteReader& r, ResumeMsg* m);
bool read_body(ByteReader& r, AbortMsg* m);
bool read_body(ByteReader& r, HeartbeatMsg* m);
bool read_body(ByteReader& r, ClearFaultMsg* m);
bool read_body(ByteReader& r, GetStatusMsg* m);
bool read_body(ByteReader& r, StartMsg* m);
bool read_body(ByteReader& r, CodesMsg* m);
bool read_body(ByteReader& r, HomeMsg* m);
bool read_body(ByteReader& r, MoveToMsg* m);
bool read_body(ByteReader& r, JogMsg* m);
bool read_body(ByteReader& r, GetSettingMsg* m);
bool read_body(ByteReader& r, SetSettingMsg* m);
bool read_body(ByteReader& r, SaveSettingsMsg* m);
bool read_body(ByteReader& r, HelloMsg* m);
bool read_body(ByteReader& r, AckMsg* m);
bool read_body(ByteReader& r, NakMsg* m);
bool read_body(ByteReader& r, StatusMsg* m);
bool read_body(ByteReader& r, SettingMsg* m);

// Encodes a message as a whole wire frame (COBS and delimiter included) into `out`. Returns the
// bytes written, or 0 for an invalid message or a too small buffer.
template <typename Message>
size_t encode_message(const Message& message, uint8_t seq, uint8_t* out, size_t out_capacity) {
  if (!is_valid(message)) {
    return 0;
  }
  uint8_t body[kMaxBodySize];
  ByteWriter writer(body, sizeof body);
  write_body(message, writer);
  if (!writer.ok()) {
    return 0;
  }
  return encode_frame(static_cast<uint8_t>(Message::kType), seq, body, writer.size(), out,
                      out_capacity);
}

enum class DecodeResult : uint8_t {
  kOk,
  kWrongType,  // the frame holds another message type
  kBadLength,
  kBadField,
};

// Decodes the body of a frame of type Message::kType (after FrameDecoder returned kFrame).
template <typename Message>
DecodeResult decode_message(uint8_t type, const uint8_t* body, size_t body_size, Message* out) {
  if (type != static_cast<uint8_t>(Message::kType)) {
    return DecodeResult::kWrongType;
  }
  ByteReader reader(body, body_size);
  if (!read_body(reader, out)) {
    return reader.done() ? DecodeResult::kBadField : DecodeResult::kBadLength;
  }
  return DecodeResult::kOk;
}

template <typename Message>
DecodeResult decode_message(const FrameDecoderCore& frame, Message* out) {
  return decode_message(frame.type(), frame.body(), frame.body_size(), out);
}

// A CODES body checked where it lies, its codes not copied: the controller queues them straight
// from the frame. The same checks, and so the same result, as decode_message into a CodesMsg
// (whose read_body uses this).
struct CodesView {
  uint32_t first_index;
  uint8_t count;
  const uint8_t* packed;  // (count + 1) / 2 bytes inside the body, two codes a byte
};
DecodeResult decode_codes(const uint8_t* body, size_t body_size, CodesView* out);

}  // namespace autoseal

#endif  // AUTOSEAL_MESSAGES_H
