// Runs a StreamSession against the real firmware core on sim::SimMachine in simulated time, with
// optional byte faults on either direction: deterministic, so every test is repeatable.
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include "autoseal/sender/session.h"
#include "autoseal/sim/sim_config.h"
#include "autoseal/sim/sim_machine.h"

namespace autoseal::sender::testing {

struct LineFaults {
  double drop = 0;       // per byte
  double corrupt = 0;    // per byte, one bit flipped
  double duplicate = 0;  // per byte
  double garbage_per_ms = 0;  // probability per ms of a 16-byte random burst
  bool cut = false;      // nothing passes
};

struct Executed {
  uint32_t index;
  DirectionCode code;
  uint32_t session_id;
};

// Records every notice and the outcome; counts frames written per type.
class RecordingObserver : public SessionObserver {
 public:
  void on_notice(Severity, const char* kind, const std::string& text) override {
    notices.push_back(std::string(kind) + ": " + text);
  }
  void on_finished(const Outcome& o) override { finished.push_back(o); }
  void on_frame_sent(uint8_t type, uint8_t, std::span<const uint8_t>) override {
    sent_types.push_back(type);
  }
  bool saw_notice(const std::string& kind) const {
    for (const auto& n : notices) {
      if (n.rfind(kind + ":", 0) == 0) return true;
    }
    return false;
  }
  std::vector<std::string> notices;
  std::vector<Outcome> finished;
  std::vector<uint8_t> sent_types;
};

class SimHarness : public LinkWriter {
 public:
  explicit SimHarness(uint64_t seed = 1, uint32_t baud = 115200)
      : machine_(sim::SimConfig{}.plant, sim::SimConfig{}.controller, baud, seed), random_(seed) {
    machine_.set_code_done([this](const core::CodeDone& d) {
      executed.push_back({d.index, d.code, machine_.controller().session_id()});
      if (on_code_done) on_code_done(d);
    });
  }

  // LinkWriter: host -> controller, through the faults.
  void write(std::span<const uint8_t> bytes) override {
    write_times.push_back(now());
    std::vector<uint8_t> out;
    apply(to_controller, bytes, out);
    machine_.host_write(out);
  }

  TimePoint now() const { return TimePoint{} + std::chrono::milliseconds(machine_.elapsed_ms()); }

  // Runs the session until it finishes or `limit_ms` of simulated time pass. `each_ms` runs
  // once per millisecond before the session sees time (to inject events).
  void run(StreamSession& session, uint64_t limit_ms,
           const std::function<void(uint64_t ms)>& each_ms = {}) {
    const uint64_t start = machine_.elapsed_ms();
    if (session.phase() == Phase::kNotStarted) session.begin(now());
    while (!session.finished() && machine_.elapsed_ms() - start < limit_ms) {
      machine_.step();
      if (each_ms) each_ms(machine_.elapsed_ms() - start);
      std::vector<uint8_t> in = machine_.host_read();
      std::vector<uint8_t> out;
      apply(to_host, in, out);
      if (random_chance(to_host.garbage_per_ms)) add_garbage(out);
      if (!out.empty()) session.on_bytes(out, now());
      if (!session.finished() && now() >= session.next_deadline()) session.service(now());
    }
  }
  // Lets the machine run on its own (no host) for `ms`.
  void idle(uint64_t ms) {
    for (uint64_t i = 0; i < ms; ++i) {
      machine_.step();
      (void)machine_.host_read();
    }
  }

  sim::SimMachine& machine() { return machine_; }

  // The noisy line, both ways: 1% of bytes dropped, 1e-3 flipped and 1e-3 doubled, and a
  // 16-byte garbage burst about once a second.
  void make_lossy() {
    for (LineFaults* f : {&to_controller, &to_host}) {
      f->drop = 0.01;
      f->corrupt = 1e-3;
      f->duplicate = 1e-3;
      f->garbage_per_ms = 1e-3;
    }
  }

  LineFaults to_controller;
  LineFaults to_host;
  std::vector<Executed> executed;
  std::vector<TimePoint> write_times;
  std::function<void(const core::CodeDone&)> on_code_done;

 private:
  bool random_chance(double p) {
    return p > 0 && std::uniform_real_distribution<double>(0, 1)(random_) < p;
  }
  void add_garbage(std::vector<uint8_t>& out) {
    for (int i = 0; i < 16; ++i) out.push_back(static_cast<uint8_t>(random_()));
  }
  void apply(const LineFaults& f, std::span<const uint8_t> in, std::vector<uint8_t>& out) {
    if (f.cut) return;
    if (random_chance(f.garbage_per_ms)) add_garbage(out);
    for (uint8_t b : in) {
      if (random_chance(f.drop)) continue;
      if (random_chance(f.corrupt)) b = static_cast<uint8_t>(b ^ (1u << (random_() % 8)));
      out.push_back(b);
      if (random_chance(f.duplicate)) out.push_back(b);
    }
  }

  sim::SimMachine machine_;
  std::mt19937_64 random_;
};

// A reproducible job: a wandering path of all nine codes.
inline std::vector<DirectionCode> make_codes(size_t n, uint64_t seed) {
  std::mt19937_64 random(seed);
  std::vector<DirectionCode> codes;
  codes.reserve(n);
  for (size_t i = 0; i < n; ++i) {
    codes.push_back(direction_code_from_value(static_cast<uint8_t>(random() % kDirectionCodeCount)));
  }
  return codes;
}

}  // namespace autoseal::sender::testing
