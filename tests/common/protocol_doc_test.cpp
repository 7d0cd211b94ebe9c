// Keeps docs/protocol.md true: every worked example in it is re-encoded here from the same field
// values and must appear in the document byte for byte, as a line "wire: XX XX ...".
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "autoseal/messages.h"

#ifndef AUTOSEAL_PROTOCOL_DOC
#error "AUTOSEAL_PROTOCOL_DOC must name docs/protocol.md"
#endif

namespace autoseal {
namespace {

template <typename M>
std::string wire_line(const M& m, uint8_t seq) {
  uint8_t out[kMaxWireFrameSize];
  const size_t n = encode_message(m, seq, out, sizeof out);
  std::string line = "wire:";
  for (size_t i = 0; i < n; ++i) {
    char hex[4];
    std::snprintf(hex, sizeof hex, " %02X", out[i]);
    line += hex;
  }
  return line;
}

std::string document() {
  std::ifstream in(AUTOSEAL_PROTOCOL_DOC);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

struct Example {
  const char* name;
  std::string line;
};

std::vector<Example> examples() {
  HelloMsg hello{};
  hello.protocol_version = kProtocolVersion;
  hello.firmware_major = 0;
  hello.firmware_minor = 2;
  hello.firmware_patch = 0;
  hello.session_id = 0x5EA10001;
  hello.queue_capacity = 512;
  hello.counts_per_step = 480;
  hello.step_um = 1250;
  hello.max_codes_per_frame = kMaxCodesPerFrame;
  hello.reset_cause = ResetCause::kWatchdog;
  hello.previous_session_id = 0x5EA10000;
  hello.previous_done_index = 412;
  hello.travel_x_mm = 500;
  hello.travel_y_mm = 400;
  hello.homing_seek_mm_s = 15;
  hello.homing_feed_mm_s = 2;
  hello.homing_pulloff_um = 2000;
  hello.settings_count = 37;
  hello.settings_origin = SettingsOrigin::kStored;

  CodesMsg codes{};
  codes.first_index = 0;
  for (int v : {3, 3, 2, 3, 4}) codes.push(direction_code_from_value(static_cast<uint8_t>(v)));

  StatusMsg status{};
  status.session_id = 0x5EA10001;
  status.state = ControllerState::kFault;
  status.fault = FaultCode::kEmergencyStop;
  status.hold_reason = HoldReason::kNone;
  status.done_index = 37;
  status.next_index = 240;
  status.end_index = 1016;
  status.position_x_steps = 12;
  status.position_y_steps = 25;
  status.encoder_x = 5760;
  status.encoder_y = 12000;
  status.queue_used = 203;
  status.underruns = 0;
  status.link = {41, 0, 1, 0, 1, 2, 0};
  status.machine_x_counts = 5760;
  status.machine_y_counts = 12000;
  status.inputs = kInputEstop;
  status.flags = kFlagHomed;
  status.settings_origin = SettingsOrigin::kStored;
  status.job_end = JobEnd::kFault;

  StatusMsg internal = status;
  internal.fault = FaultCode::kInternal;
  internal.internal_fault = InternalFault::kReferenceOutsideQueue;
  internal.link = {41, 0, 1, 0, 1, 0, 0};

  return {
      {"CONNECT", wire_line(ConnectMsg{}, 0x00)},
      {"HELLO", wire_line(hello, 0x00)},
      {"START", wire_line(StartMsg{0, 1016, 96, 144}, 0x01)},
      {"HOME", wire_line(HomeMsg{kHomeX | kHomeY}, 0x0B)},
      {"MOVE_TO", wire_line(MoveToMsg{46080, 69120, 0}, 0x0C)},
      {"JOG", wire_line(JogMsg{-1, 0, 5000, 1}, 0x0D)},
      {"GET_SETTING", wire_line(GetSettingMsg{19}, 0x0E)},
      {"SETTING", wire_line(SettingMsg{0x0E, 19, 37, 500}, 0x05)},
      {"SET_SETTING", wire_line(SetSettingMsg{19, 480}, 0x0F)},
      {"SAVE_SETTINGS", wire_line(SaveSettingsMsg{}, 0x10)},
      {"CODES", wire_line(codes, 0x02)},
      {"ACK", wire_line(AckMsg{0x5EA10001, 0x02, ControllerState::kRunning, 5, 0, 507}, 0x01)},
      {"NAK", wire_line(NakMsg{0x5EA10001, 0x07, NakReason::kGap, 240}, 0x02)},
      {"HEARTBEAT", wire_line(HeartbeatMsg{}, 0x05)},
      {"PAUSE", wire_line(PauseMsg{}, 0x06)},
      {"RESUME", wire_line(ResumeMsg{}, 0x07)},
      {"ABORT", wire_line(AbortMsg{}, 0x08)},
      {"CLEAR_FAULT", wire_line(ClearFaultMsg{}, 0x09)},
      {"GET_STATUS", wire_line(GetStatusMsg{}, 0x0A)},
      {"STATUS", wire_line(status, 0x03)},
      {"STATUS internal", wire_line(internal, 0x04)},
  };
}

TEST(ProtocolDoc, EveryWorkedExampleMatchesTheEncoder) {
  const std::string doc = document();
  ASSERT_FALSE(doc.empty()) << "cannot read " << AUTOSEAL_PROTOCOL_DOC;
  for (const Example& e : examples()) {
    EXPECT_NE(doc.find(e.line + "\n"), std::string::npos)
        << e.name << ": docs/protocol.md should show\n" << e.line;
  }
}

TEST(ProtocolDoc, StatesLimitsAndTypesAreTheCodes) {
  const std::string doc = document();
  std::vector<std::string> facts = {
      "| 0x01 | CONNECT", "| 0x02 | START", "| 0x03 | CODES", "| 0x04 | PAUSE",
      "| 0x05 | RESUME", "| 0x06 | ABORT", "| 0x07 | HEARTBEAT", "| 0x08 | CLEAR_FAULT",
      "| 0x09 | GET_STATUS", "| 0x0A | HOME", "| 0x0B | MOVE_TO", "| 0x0C | JOG",
      "| 0x0D | GET_SETTING", "| 0x0E | SET_SETTING", "| 0x0F | SAVE_SETTINGS",
      "| 0x81 | HELLO", "| 0x82 | ACK", "| 0x83 | NAK", "| 0x84 | STATUS", "| 0x85 | SETTING",
      "| 0 | IDLE", "| 1 | RUNNING", "| 2 | STOPPING", "| 3 | HOLD", "| 4 | FAULT",
      "| 5 | HOMING", "| 6 | MOVING", "| 7 | JOGGING",
      "max body " + std::to_string(kMaxBodySize) + " bytes",
      "max " + std::to_string(kMaxCodesPerFrame) + " codes per frame",
      "protocol version " + std::to_string(kProtocolVersion),
      "### HELLO (0x81), " + std::to_string(kHelloBodySize) + " bytes",
      "### START (0x02), " + std::to_string(kStartBodySize) + " bytes",
      "### HOME (0x0A), " + std::to_string(kHomeBodySize) + " byte",
      "### MOVE_TO (0x0B), " + std::to_string(kMoveToBodySize) + " bytes",
      "### JOG (0x0C), " + std::to_string(kJogBodySize) + " bytes",
      "### GET_SETTING (0x0D), " + std::to_string(kGetSettingBodySize) + " byte",
      "### SET_SETTING (0x0E), " + std::to_string(kSetSettingBodySize) + " bytes",
      "SETTING (0x85), " + std::to_string(kSettingBodySize) + " bytes",
      "dead-man " + std::to_string(kJogDeadManMs) + " ms",
      "at rest within " + std::to_string(kJogStopMs) + " ms",
      "### ACK (0x82), " + std::to_string(kAckBodySize) + " bytes",
      "### NAK (0x83), " + std::to_string(kNakBodySize) + " bytes",
      "### STATUS (0x84), " + std::to_string(kStatusBodySize) + " bytes",
      "see below, " + std::to_string(kStatusBodySize) + " bytes",
  };
  for (uint8_t v = 0; v < kInternalFaultCount; ++v) {
    const auto reason = static_cast<InternalFault>(v);
    facts.push_back("| " + std::to_string(v) + " | " + internal_fault_name(reason) + " |");
  }
  for (uint8_t v = 0; v < kFaultCodeCount; ++v) {
    facts.push_back("| " + std::to_string(v) + " | " + fault_code_name(static_cast<FaultCode>(v)) + " |");
  }
  for (uint8_t v = 1; v < kNakReasonCount; ++v) {
    facts.push_back("| " + std::to_string(v) + " | " + nak_reason_name(static_cast<NakReason>(v)) + " |");
  }
  for (uint8_t v = 1; v < kHomingFailureCount; ++v) {
    facts.push_back("| " + std::to_string(v) + " | " +
                    homing_failure_name(static_cast<HomingFailure>(v)) + " |");
  }
  for (uint8_t v = 0; v < kJobEndCount; ++v) {
    facts.push_back("| " + std::to_string(v) + " | " + job_end_name(static_cast<JobEnd>(v)) + " |");
  }
  for (uint8_t v = 0; v < kSettingsOriginCount; ++v) {
    facts.push_back("| " + std::to_string(v) + " | " +
                    settings_origin_name(static_cast<SettingsOrigin>(v)) + " |");
  }
  for (const std::string& fact : facts) {
    EXPECT_NE(doc.find(fact), std::string::npos) << "docs/protocol.md lacks: " << fact;
  }
}

}  // namespace
}  // namespace autoseal
