// Test rig for the controller core: the core on the simulated board (SimMachine: plant, UART
// wire, 1 ms ticks) with a host end that encodes requests and decodes replies frame by frame.
#pragma once

#include <deque>
#include <vector>

#include <gtest/gtest.h>

#include "autoseal/frame.h"
#include "autoseal/messages.h"
#include "autoseal/sim/sim_machine.h"

namespace autoseal::test {

struct Reply {
  uint8_t type;
  uint8_t seq;
  std::vector<uint8_t> body;
};

class Rig {
 public:
  explicit Rig(core::ControllerConfig config = {}, sim::PlantParams plant = {}, uint32_t baud = 0)
      : machine(plant, config, baud, 42) {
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

  uint8_t start(uint32_t first, uint32_t end) { return send(StartMsg{first, end, 0, 0}); }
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
