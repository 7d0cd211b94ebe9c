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
#include <cstdlib>
#include <optional>
#include <functional>
#include <random>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "autoseal/core/controller.h"
#include "autoseal/direction_code.h"
#include "autoseal/sender/machine_frame.h"
#include "autoseal/sender/machine_session.h"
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
  // it sent reach the session (through the faults) and the session's timers run if due. The
  // session is a StreamSession (a job) or a MachineSession (homing, travel moves, ...).
  template <typename Session, typename EachMs>
  void step(Session& session, EachMs&& each_ms) {
    if (not_started(session)) session.begin(now());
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
  static bool not_started(const StreamSession& s) { return s.phase() == Phase::kNotStarted; }
  static bool not_started(const MachineSession& s) { return s.phase() == MachinePhase::kNotStarted; }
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

// The plant of a machine for the session tests: its travel, hard stops and limit switches on,
// the travel the controller's, powered up near machine zero at (30, 20) table mm.
inline sim::PlantParams machine_plant(const core::ControllerConfig& controller) {
  sim::PlantParams p;
  p.limits = true;
  p.x.travel_mm = controller.travel_x_mm;
  p.y.travel_mm = controller.travel_y_mm;
  p.x.start_mm = 30.0;
  p.y.start_mm = 20.0;
  return p;
}

// The firmware core on the host with the default controller on a machine plant (limits on, the
// controller's travel), `seed` for both the machine and the line: what most session tests run
// against. Not homed at power-up: a job needs prepare_job() first.
class SimHarness : public SimulatedLine<sim::SimMachine> {
 public:
  explicit SimHarness(uint64_t seed = 1, uint32_t baud = 115200)
      : SimulatedLine(seed, machine_plant(core::ControllerConfig{}), core::ControllerConfig{}, baud, seed) {}
};

// Where make_codes' jobs start (Job::start_x_steps/start_y_steps): (250, 200) mm, the middle of
// the default 500 x 400 mm travel at 1.25 mm per step; and how far their path may wander from it,
// steps each way, so that it stays inside the travel.
inline constexpr LatticePoint kJobStart{200, 160};
inline constexpr int kJobReachXSteps = 150;
inline constexpr int kJobReachYSteps = 120;

// A reproducible job: a wandering path of all nine codes that stays within kJobReach*Steps of its
// start (a code that would leave that box is replaced by its opposite).
inline std::vector<DirectionCode> make_codes(size_t n, uint64_t seed) {
  std::mt19937_64 random(seed);
  std::vector<DirectionCode> codes;
  codes.reserve(n);
  int x = 0, y = 0;
  for (size_t i = 0; i < n; ++i) {
    auto code = direction_code_from_value(static_cast<uint8_t>(random() % kDirectionCodeCount));
    StepDelta d = delta_of(code);
    if (std::abs(x + d.dx) > kJobReachXSteps || std::abs(y + d.dy) > kJobReachYSteps) {
      (void)code_for_delta(-d.dx, -d.dy, &code);  // the opposite move: back into the box
      d = delta_of(code);
    }
    x += d.dx;
    y += d.dy;
    codes.push_back(code);
  }
  return codes;
}

// A job of `codes` from `first_index`, code 0 starting at `start`: code first_index starts where
// the codes before it lead (sender::position_before), as sealsend computes it for --resume-from.
inline Job job_of(std::span<const DirectionCode> codes, uint32_t first_index, std::optional<double> step_mm,
                  LatticePoint start = kJobStart) {
  Job job{codes, first_index, step_mm};
  const LatticePoint p = position_before(codes, 0, first_index, start);
  job.start_x_steps = p.x;
  job.start_y_steps = p.y;
  return job;
}

// What prepare_job() came to: the machine session's outcome, and the options for the job's
// StreamSession as sealsend makes them after a machine session (stream_options()): seqs going on
// from the machine session's, CONNECT at once (the port was talked through, no boot HELLO comes).
struct Prepared {
  MachineOutcome outcome;
  SessionOptions options;
};

// Prepares the machine for `job` the way sealsend does before a job, with the sender library's
// MachineSession over the line: ABORT of a job an earlier run left (RUNNING, HOLD), HOME when the
// machine is not homed (at power-up, after a reset), then MOVE_TO the start of the job's first
// code. The line's faults are put aside meanwhile (the preparation is on a clean line; the job
// that follows runs under the test's faults) and the writes it made are forgotten (write_times is
// the job's). `first_seq` is the machine session's.
template <typename Machine>
Prepared prepare_job(SimulatedLine<Machine>& line, const Job& job, uint8_t first_seq,
                     SessionObserver* observer = nullptr, uint64_t limit_ms = 120'000) {
  SessionObserver quiet;
  MachineOptions mo;
  mo.first_seq = first_seq;
  const LineFaults to_controller = line.to_controller;
  const LineFaults to_host = line.to_host;
  line.to_controller = line.to_host = LineFaults{};
  MachineSession session(mo, line, observer != nullptr ? *observer : quiet);
  enum class Stage { kConnecting, kAborted, kQueued } stage = Stage::kConnecting;
  line.run(session, limit_ms, [&](uint64_t) {
    if (stage == Stage::kQueued || !session.idle()) return;
    const TimePoint now = line.now();
    const ControllerState state = session.last_status()->state;
    if (stage == Stage::kConnecting && (state == ControllerState::kRunning ||
                                        state == ControllerState::kStopping ||
                                        state == ControllerState::kHold)) {
      // A job an earlier run left: ABORT it first (its carriage stopped somewhere along a code).
      session.enqueue(MachineOp::abort_job(), now);
      session.enqueue(MachineOp::status(), now);
      stage = Stage::kAborted;
      return;
    }
    stage = Stage::kQueued;
    const MachineGeometry g = *session.geometry();
    if ((session.last_status()->flags & kFlagHomed) == 0) session.enqueue(MachineOp::home(), now);
    session.enqueue(MachineOp::move_to(job.start_x_steps * g.counts_per_step,
                                       job.start_y_steps * g.counts_per_step), now);
    session.close(now);
  });
  line.to_controller = to_controller;
  line.to_host = to_host;
  line.write_times.clear();
  Prepared p;
  if (session.finished()) {
    p.outcome = session.outcome();
  } else {
    p.outcome.code = ExitCode::kLinkLost;
    p.outcome.message = "the preparation did not end within " + std::to_string(limit_ms) + " ms";
  }
  p.options.first_seq = session.next_seq();
  p.options.timing.connect_probe_after = std::chrono::milliseconds(0);
  return p;
}

}  // namespace autoseal::sender::testing
