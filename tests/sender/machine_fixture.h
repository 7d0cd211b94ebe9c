// For the machine session's unit tests: the session on a WireLog, made-up time, and the
// controller's answers written by hand and fed as the bytes of real frames.
#pragma once

#include <chrono>
#include <cstdint>
#include <span>

#include "autoseal/messages.h"
#include "autoseal/sender/machine_session.h"
#include "autoseal/sender/settings_table.h"
#include "part_fixture.h"

namespace autoseal::sender::testing {

inline HelloMsg machine_hello() {
  HelloMsg h{};
  h.protocol_version = kProtocolVersion;
  h.session_id = kSession;
  h.queue_capacity = 512;
  h.counts_per_step = 480;
  h.step_um = 1250;
  h.max_codes_per_frame = 60;
  h.reset_cause = ResetCause::kPowerOn;
  h.travel_x_mm = 500;
  h.travel_y_mm = 400;
  h.homing_seek_mm_s = 15;
  h.homing_feed_mm_s = 2;
  h.homing_pulloff_um = 2000;
  h.settings_count = static_cast<uint8_t>(settings_table().size());
  h.settings_origin = SettingsOrigin::kDefaultsBlank;
  return h;
}

inline StatusMsg machine_status(ControllerState state, bool homed, int32_t x = 0, int32_t y = 0) {
  StatusMsg s = status_of(state);
  s.flags = homed ? kFlagHomed : 0;
  s.machine_x_counts = x;
  s.machine_y_counts = y;
  s.settings_origin = SettingsOrigin::kDefaultsBlank;
  return s;
}

inline StatusMsg fault_status(FaultCode fault, uint8_t detail) {
  StatusMsg s = machine_status(ControllerState::kFault, false);
  s.fault = fault;
  s.fault_detail = detail;
  return s;
}

// Bytes of one controller frame, as the port delivers them.
template <typename Message>
std::vector<uint8_t> wire_of(const Message& m, uint8_t seq = 0) {
  uint8_t buffer[kMaxWireFrameSize];
  const size_t n = encode_message(m, seq, buffer, sizeof buffer);
  return std::vector<uint8_t>(buffer, buffer + n);
}

struct MachineBench {
  explicit MachineBench(MachineOptions o = {}) : options(o), session(options, wire, notices) {}

  template <typename Message>
  void answer(const Message& m, int64_t ms) {
    const auto bytes = wire_of(m);
    ASSERT_FALSE(bytes.empty()) << "an invalid message in the test";
    session.on_bytes(bytes, at_ms(ms));
  }
  // Connects: HELLO at 10 ms, the STATUS answer at 20 ms.
  void connect(const StatusMsg& status) {
    session.begin(at_ms(0));
    answer(machine_hello(), 10);
    answer(status, 20);
  }
  const WrittenFrame& last(MessageType type) const {
    static const WrittenFrame none{MessageType::kHeartbeat, 0, {}};
    const auto& frames = wire.frames;
    for (auto it = frames.rbegin(); it != frames.rend(); ++it) {
      if (it->type == type) return *it;
    }
    return none;
  }
  AckMsg ack(MessageType type, ControllerState state) const {
    return ack_of(last(type).seq, state, 0, 0, 0);
  }
  NakMsg nak(MessageType type, NakReason reason) const { return nak_of(last(type).seq, reason, 0); }
  // Runs service() at every deadline up to `to_ms`, answering each GET_STATUS with `status` and
  // each JOG with an ACK in `jog_state`.
  void run_answering(int64_t to_ms, const StatusMsg& status,
                     ControllerState jog_state = ControllerState::kJogging) {
    while (!session.finished()) {
      const TimePoint t = session.next_deadline();
      if (t == TimePoint::max() || t > at_ms(to_ms)) return;
      const size_t before = wire.frames.size();
      session.service(t);
      const int64_t ms = std::chrono::duration_cast<std::chrono::milliseconds>(t - TimePoint{}).count();
      for (size_t i = before; i < wire.frames.size(); ++i) {
        const WrittenFrame f = wire.frames[i];
        if (f.type == MessageType::kGetStatus) answer(status, ms);
        if (f.type == MessageType::kJog) answer(ack_of(f.seq, jog_state, 0, 0, 0), ms);
      }
    }
  }

  MachineOptions options;
  WireLog wire;
  NoticeLog notices;
  MachineSession session;
};

}  // namespace autoseal::sender::testing
