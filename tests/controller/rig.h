// Test rig for the controller core: the core on the simulated board (SimMachine: plant, UART
// wire, 1 ms ticks) with a host end that encodes requests and decodes replies frame by frame.
// The plant has its travel, hard stops and switches (PlantParams::limits), the travel the
// controller's; a job's START needs the machine homed and the carriage at the job's start, so
// start() first homes (HOME) and travels there (MOVE_TO), through the protocol like a sender.
#pragma once

#include <cmath>
#include <deque>
#include <optional>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "autoseal/frame.h"
#include "autoseal/messages.h"
#include "autoseal/core/motion.h"
#include "autoseal/sim/sim_machine.h"

namespace autoseal::test {

struct Reply {
  uint8_t type;
  uint8_t seq;
  std::vector<uint8_t> body;
};

// The plant of a machine: its limits on and its travel the controller's, powered up at
// (x_mm, y_mm) of the table (machine mm once homed, as the min switch trips at -2 mm and the
// pull-off is 2 mm).
inline sim::PlantParams machine_plant(const core::ControllerConfig& config, double x_mm = 30.0,
                                      double y_mm = 20.0) {
  sim::PlantParams p;
  p.limits = true;
  p.x.travel_mm = config.travel_x_mm;
  p.y.travel_mm = config.travel_y_mm;
  p.x.start_mm = x_mm;
  p.y.start_mm = y_mm;
  return p;
}

class Rig {
 public:
  explicit Rig(core::ControllerConfig config = {}, std::optional<sim::PlantParams> plant = {},
               uint32_t baud = 0)
      : machine(plant ? *plant : machine_plant(config), config, baud, 42) {
    // The job's start: the middle of the travel, on the lattice.
    const double step_mm = config.step_um / 1000.0;
    job_start = {static_cast<int32_t>(config.travel_x_mm / 2 / step_mm),
                 static_cast<int32_t>(config.travel_y_mm / 2 / step_mm)};
    step(2);
  }

  // Steps the machine and collects every frame it sends.
  void step(uint32_t ms = 1) {
    for (uint32_t i = 0; i < ms; ++i) {
      machine.step();
      collect();
    }
  }

  template <typename Message>
  uint8_t send(const Message& message, int seq = -1) {
    const uint8_t s = seq < 0 ? ++seq_ : static_cast<uint8_t>(seq);
    uint8_t wire[kMaxWireFrameSize];
    const size_t n = encode_message(message, s, wire, sizeof wire);
    EXPECT_GT(n, 0u);
    machine.host_write(wire, n);
    step(2);
    return s;
  }
  // A frame with any type and body (for malformed requests).
  uint8_t send_raw(uint8_t type, const std::vector<uint8_t>& body) {
    const uint8_t s = ++seq_;
    uint8_t wire[kMaxWireFrameSize];
    const size_t n = encode_frame(type, s, body.data(), body.size(), wire, sizeof wire);
    machine.host_write(wire, n);
    step(2);
    return s;
  }
  void send_bytes(const std::vector<uint8_t>& bytes) {
    machine.host_write(bytes);
    step(2);
  }

  // Pops the oldest reply of type Message (skipping others when `skip_others`).
  template <typename Message>
  bool pop(Message* out, uint8_t* seq = nullptr) {
    while (!replies.empty()) {
      const Reply r = replies.front();
      replies.pop_front();
      if (r.type == static_cast<uint8_t>(Message::kType)) {
        if (seq != nullptr) *seq = r.seq;
        return decode_message(r.type, r.body.data(), r.body.size(), out) == DecodeResult::kOk;
      }
    }
    return false;
  }
  AckMsg ack(uint8_t acked_seq) {
    AckMsg a{};
    while (pop(&a)) {
      if (a.acked_seq == acked_seq) return a;
    }
    ADD_FAILURE() << "no ACK for seq " << int(acked_seq);
    return a;
  }
  NakMsg nak(uint8_t rejected_seq) {
    NakMsg n{};
    while (pop(&n)) {
      if (n.rejected_seq == rejected_seq) return n;
    }
    ADD_FAILURE() << "no NAK for seq " << int(rejected_seq);
    return n;
  }
  size_t count(MessageType type) const {
    size_t n = 0;
    for (const Reply& r : replies) n += r.type == static_cast<uint8_t>(type);
    return n;
  }

  // Homes both axes (HOME, heartbeats meanwhile); true when it ended homed and IDLE.
  bool home(uint8_t axes = kHomeX | kHomeY, uint32_t max_ms = 120000) {
    const uint8_t seq = send(HomeMsg{axes});
    AckMsg a{};
    bool acked = false;
    while (pop(&a)) acked |= a.acked_seq == seq;
    if (!acked) return false;
    return run_until([&] { return state() != ControllerState::kHoming; }, max_ms) &&
           state() == ControllerState::kIdle && controller().homed();
  }
  // MOVE_TO a machine position in counts; true when it ended IDLE.
  bool move_to(int32_t x_counts, int32_t y_counts, uint32_t speed_um_s = 0,
               uint32_t max_ms = 200000) {
    send(MoveToMsg{x_counts, y_counts, speed_um_s});
    return run_until([&] { return state() != ControllerState::kMoving; }, max_ms) &&
           state() == ControllerState::kIdle;
  }
  // Homed (once) and at job_start: what a START needs.
  void prepare_job() {
    const int32_t cps = controller().config().counts_per_step();
    if (!controller().homed()) {
      ASSERT_TRUE(home()) << "homing failed: " << describe();
    }
    if (controller().machine_x_counts() != job_start.x * cps ||
        controller().machine_y_counts() != job_start.y * cps) {
      ASSERT_TRUE(move_to(job_start.x * cps, job_start.y * cps)) << describe();
    }
    replies.clear();  // the heartbeats' seqs have wrapped: old ACKs would answer new seqs
  }
  StartMsg start_msg(uint32_t first, uint32_t end) const {
    return StartMsg{first, end, job_start.x, job_start.y};
  }
  // START a job [first, end) at job_start (homing and travelling there first when needed), then
  // wait for the nozzle to settle (the reference waits for it).
  uint8_t start(uint32_t first, uint32_t end) {
    if (state() == ControllerState::kIdle) prepare_job();
    const uint8_t seq = send(start_msg(first, end));
    step(controller().config().nozzle_settle_ms);
    return seq;
  }
  std::string describe() {
    const auto& c = controller();
    return std::string("state ") + controller_state_name(c.state()) + ", fault " +
           fault_description(c.fault(), c.internal_fault(), c.fault_detail()) + ", machine " +
           std::to_string(c.machine_x_counts()) + "," + std::to_string(c.machine_y_counts());
  }
  uint8_t codes(uint32_t first, const std::vector<DirectionCode>& codes) {
    CodesMsg m{};
    m.first_index = first;
    for (DirectionCode c : codes) m.push(c);
    return send(m);
  }
  // Steps until `done()` or `max_ms` passes, feeding heartbeats every 100 ms.
  template <typename Pred>
  bool run_until(Pred done, uint32_t max_ms, bool heartbeats = true) {
    for (uint32_t t = 0; t < max_ms; ++t) {
      if (done()) return true;
      if (heartbeats && t % 100 == 99) send(HeartbeatMsg{});
      step();
    }
    return done();
  }

  core::Controller& controller() { return machine.controller(); }
  ControllerState state() { return machine.controller().state(); }

  sim::SimMachine machine;
  std::deque<Reply> replies;
  core::LatticePoint job_start{0, 0};  // where start() starts jobs, steps from machine zero

 private:
  void collect() {
    for (uint8_t byte : machine.host_read()) {
      if (decoder_.push(byte) == FrameStatus::kFrame) {
        replies.push_back({decoder_.type(), decoder_.seq(),
                           std::vector<uint8_t>(decoder_.body(), decoder_.body() + decoder_.body_size())});
      }
    }
  }
  FrameDecoder decoder_;
  uint8_t seq_ = 0;
};

}  // namespace autoseal::test
