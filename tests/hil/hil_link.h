// A raw-frame host for the image in simavr: encodes messages onto AvrMachine's UART, steps it
// millisecond by millisecond, decodes every reply (HELLO, ACK, NAK, STATUS) and keeps the link
// alive with a HEARTBEAT every 100 ms when asked. For the board tests (limit switches, buttons,
// nozzle), which need frames the sender library has no call for. Plus the job set-up that works
// on both kinds of core: the one without homing (a job runs where the carriage stands) and the
// one with it (HOME, MOVE_TO the start, then START there).
#pragma once

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <functional>
#include <optional>
#include <vector>

#include "autoseal/core/controller_config.h"
#include "autoseal/frame.h"
#include "autoseal/messages.h"
#include "autoseal/sim/avr_machine.h"

namespace autoseal::sim::hil {

struct RawLink {
  explicit RawLink(AvrMachine& machine) : m(machine) {}
  AvrMachine& m;
  FrameDecoder decoder;
  uint8_t seq = 0;
  bool heartbeats = false;  // a HEARTBEAT every 100 ms of pump()
  uint64_t last_sent_ms = 0;
  std::vector<HelloMsg> hellos;
  std::vector<AckMsg> acks;
  std::vector<NakMsg> naks;
  std::vector<StatusMsg> statuses;

  // Sends `msg`; returns its seq.
  template <typename M>
  uint8_t send(const M& msg) {
    uint8_t wire[kMaxWireFrameSize];
    const uint8_t s = seq++;
    const size_t n = encode_message(msg, s, wire, sizeof wire);
    EXPECT_GT(n, 0u);
    m.host_write(wire, n);
    last_sent_ms = m.elapsed_ms();
    return s;
  }
  void read() {
    for (uint8_t b : m.host_read()) {
      if (decoder.push(b) != FrameStatus::kFrame) continue;
      HelloMsg h;
      AckMsg a;
      NakMsg n;
      StatusMsg s;
      if (decode_message(decoder, &h) == DecodeResult::kOk) hellos.push_back(h);
      if (decode_message(decoder, &a) == DecodeResult::kOk) acks.push_back(a);
      if (decode_message(decoder, &n) == DecodeResult::kOk) naks.push_back(n);
      if (decode_message(decoder, &s) == DecodeResult::kOk) statuses.push_back(s);
    }
  }
  void step() {
    if (heartbeats && m.elapsed_ms() - last_sent_ms >= 100) send(HeartbeatMsg{});
    m.step();
    read();
  }
  void pump(uint32_t ms) {
    for (uint32_t i = 0; i < ms; ++i) step();
  }
  // Steps until `done` holds (checked after every millisecond) or `max_ms` passed; true if it held.
  bool pump_until(const std::function<bool()>& done, uint32_t max_ms) {
    for (uint32_t i = 0; i < max_ms; ++i) {
      step();
      if (done()) return true;
    }
    return false;
  }
  // A fresh STATUS: GET_STATUS, then the first STATUS after it (nullopt if none within 50 ms).
  std::optional<StatusMsg> status() {
    const size_t before = statuses.size();
    send(GetStatusMsg{});
    if (!pump_until([&] { return statuses.size() > before; }, 50)) return std::nullopt;
    return statuses.back();
  }
  // The NAK that answered `s`, if one did.
  std::optional<NakMsg> nak_of(uint8_t s) const {
    for (const NakMsg& n : naks) {
      if (n.rejected_seq == s) return n;
    }
    return std::nullopt;
  }
  bool acked(uint8_t s) const {
    for (const AckMsg& a : acks) {
      if (a.acked_seq == s) return true;
    }
    return false;
  }
  bool answered(uint8_t s) const { return acked(s) || nak_of(s).has_value(); }
};

// Whether the image's core has homing: a HOME in IDLE is answered with anything but
// NAK(UNKNOWN_TYPE). The core of the board part's branch has none yet (it lands with the
// controller part); tests that need it skip there. Leaves the machine homing when it has it.
// The STATUS replies from link.statuses.size() at the call on are the homing's.
inline bool core_has_homing(RawLink& link, uint8_t axes = kHomeX | kHomeY) {
  const uint8_t s = link.send(HomeMsg{axes});
  link.pump_until([&] { return link.answered(s); }, 100);
  const std::optional<NakMsg> nak = link.nak_of(s);
  return !(nak && nak->reason == NakReason::kUnknownType);
}

// Whether the STATUS replies from index `from` on show `busy` (HOMING, MOVING) and then a state
// other than it, or any FAULT: that motion is over.
inline bool motion_ended(const RawLink& link, size_t from, ControllerState busy) {
  bool seen_busy = false;
  for (size_t i = from; i < link.statuses.size(); ++i) {
    const ControllerState st = link.statuses[i].state;
    if (st == ControllerState::kFault) return true;
    if (st == busy) seen_busy = true;
    else if (seen_busy) return true;
  }
  return false;
}

// Waits for the end of homing (STATUS from `from` on: HOMING, then IDLE or FAULT); then a fresh
// STATUS.
inline std::optional<StatusMsg> wait_homing_done(RawLink& link, size_t from, uint32_t max_ms) {
  if (!link.pump_until([&] { return motion_ended(link, from, ControllerState::kHoming); }, max_ms)) {
    return std::nullopt;
  }
  return link.status();
}

// Gets the image ready to START a job at the carriage's power-up position (the plant's start_mm,
// which must be on the lattice from table 0 = machine zero): with homing, HOME then MOVE_TO back
// there; without, nothing (a job starts where the carriage stands). The start point for START,
// in lattice steps from machine zero (0, 0 without homing: that core ignores it). Needs the
// plant's limits on when the core has homing. Fails the test (ADD_FAILURE) and returns false if
// homing or the travel move did not end in IDLE.
// `has_homing` (optional) says which kind of core it found.
inline bool prepare_job_here(RawLink& link, int32_t* start_x_steps, int32_t* start_y_steps,
                             bool* has_homing = nullptr) {
  *start_x_steps = 0;
  *start_y_steps = 0;
  link.heartbeats = true;
  const size_t homing_from = link.statuses.size();
  const bool homing = core_has_homing(link);
  if (has_homing != nullptr) *has_homing = homing;
  if (!homing) return true;
  const PlantParams& p = link.m.plant().params();
  const std::optional<StatusMsg> homed = wait_homing_done(link, homing_from, 120'000);
  if (!homed || homed->state != ControllerState::kIdle || (homed->flags & kFlagHomed) == 0) {
    ADD_FAILURE() << "homing did not end homed in IDLE";
    return false;
  }
  const double step_mm = core::ControllerConfig{}.step_um / 1000.0;
  *start_x_steps = static_cast<int32_t>(std::lround(p.x.start_mm / step_mm));
  *start_y_steps = static_cast<int32_t>(std::lround(p.y.start_mm / step_mm));
  const int32_t per_step = core::ControllerConfig{}.counts_per_step();
  const size_t from = link.statuses.size();
  const uint8_t s = link.send(MoveToMsg{*start_x_steps * per_step, *start_y_steps * per_step, 0});
  const bool done = link.pump_until(
      [&] { return motion_ended(link, from, ControllerState::kMoving) || link.nak_of(s).has_value(); },
      120'000);
  const std::optional<StatusMsg> st = link.status();
  if (!done || !st || st->state != ControllerState::kIdle) {
    ADD_FAILURE() << "MOVE_TO the job's start did not end in IDLE";
    return false;
  }
  return true;
}

// START [0, codes.size()) at the given start point and all the codes (they must fit the queue:
// at most 64 here); true if START was not refused.
inline bool start_codes(RawLink& link, const std::vector<DirectionCode>& codes, int32_t start_x,
                        int32_t start_y) {
  const uint8_t s = link.send(StartMsg{0, static_cast<uint32_t>(codes.size()), start_x, start_y});
  for (size_t i = 0; i < codes.size();) {
    CodesMsg c{};
    c.first_index = static_cast<uint32_t>(i);
    c.count = 0;
    while (i < codes.size() && c.push(codes[i])) ++i;
    link.send(c);
  }
  link.pump_until([&] { return link.answered(s); }, 100);
  return link.acked(s);
}

}  // namespace autoseal::sim::hil
