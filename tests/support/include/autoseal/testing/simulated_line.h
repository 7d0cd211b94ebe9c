// The serial line between the real sender (sender::StreamSession, or sender::MachineSession for
// the machine commands) and a simulated machine in the same process, in simulated time: the
// firmware core on the host (sim::SimMachine) or the real image in simavr (sim::AvrMachine). Each
// simulated millisecond the machine steps, what it sent reaches the session and the session's
// timers run, with its TimePoints taken from the machine's clock; optional byte faults on either
// direction. Deterministic, so every test is repeatable. Not a sender: the sessions are
// host/sender's, unchanged.
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <random>
#include <span>
#include <utility>
#include <vector>

#include "autoseal/core/controller.h"
#include "autoseal/direction_code.h"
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

// `Machine` is any simulated machine with step(), host_write(data, size), host_read(),
// elapsed_ms() and set_code_done(fn): sim::SimMachine and sim::AvrMachine. The line owns it.
template <typename Machine>
class SimulatedLine : public LinkWriter {
 public:
  // `seed` drives the line's faults; the rest builds the machine.
  template <typename... MachineArgs>
  explicit SimulatedLine(uint64_t seed, MachineArgs&&... machine_args)
      : machine_(std::forward<MachineArgs>(machine_args)...), random_(seed) {
    machine_.set_code_done([this](const core::CodeDone& d) {
      executed.push_back(d);
      if (on_code_done) on_code_done(d);
    });
  }
  SimulatedLine(const SimulatedLine&) = delete;  // the machine reports to this line
  SimulatedLine& operator=(const SimulatedLine&) = delete;

  // LinkWriter: host -> controller, through the faults.
  void write(std::span<const uint8_t> bytes) override {
    write_times.push_back(now());
    std::vector<uint8_t> out;
    apply(to_controller, bytes, out);
    machine_.host_write(out.data(), out.size());
  }

  // The session's clock: the machine's simulated milliseconds.
  TimePoint now() const { return TimePoint{} + std::chrono::milliseconds(machine_.elapsed_ms()); }

  // One simulated millisecond: the machine steps, `each_ms()` runs (to inject events), the bytes
  // it sent reach the session (through the faults) and the session's timers run if due.
  // `Session` is StreamSession or MachineSession (the sender's machine commands: HOME, MOVE_TO,
  // settings before a job).
  template <typename Session, typename EachMs>
  void step(Session& session, EachMs&& each_ms) {
    using SessionPhase = decltype(session.phase());
    if (session.phase() == SessionPhase::kNotStarted) session.begin(now());
    machine_.step();
    each_ms();
    std::vector<uint8_t> in = machine_.host_read();
    std::vector<uint8_t> out;
    apply(to_host, in, out);
    if (random_chance(to_host.garbage_per_ms)) add_garbage(out);
    if (!out.empty()) session.on_bytes(out, now());
    if (!session.finished() && now() >= session.next_deadline()) session.service(now());
  }
  template <typename Session>
  void step(Session& session) {
    step(session, [] {});
  }

  // Runs the session until it finishes or `limit_ms` of simulated time pass. `each_ms` runs
  // once per millisecond, with the milliseconds since this call, before the session sees time.
  template <typename Session>
  void run(Session& session, uint64_t limit_ms,
           const std::function<void(uint64_t ms)>& each_ms = {}) {
    const uint64_t start = machine_.elapsed_ms();
    while (!session.finished() && machine_.elapsed_ms() - start < limit_ms) {
      step(session, [&] {
        if (each_ms) each_ms(machine_.elapsed_ms() - start);
      });
    }
  }
  // Lets the machine run on its own (no host) for `ms`.
  void idle(uint64_t ms) {
    for (uint64_t i = 0; i < ms; ++i) {
      machine_.step();
      (void)machine_.host_read();
    }
  }

  Machine& machine() { return machine_; }
  const Machine& machine() const { return machine_; }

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
  std::vector<core::CodeDone> executed;  // every code the controller completed, in order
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

  Machine machine_;
  std::mt19937_64 random_;
};

// The firmware core on the host with the default plant and controller, `seed` for both the
// machine and the line: what most session tests run against.
class SimHarness : public SimulatedLine<sim::SimMachine> {
 public:
  explicit SimHarness(uint64_t seed = 1, uint32_t baud = 115200)
      : SimulatedLine(seed, sim::SimConfig{}.plant, sim::SimConfig{}.controller, baud, seed) {}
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
