// A whole job run in process on the image in simavr: the real sender library talks to AvrMachine
// over the simulated line of tests/support, in simulated time: MachineSession sets the image's
// travel to the plant's, homes and travels to the job's start (the controller refuses START
// unless homed and there), then StreamSession runs the job. Used by the HIL tests and
// hil_figures.
#pragma once

#include <algorithm>
#include <cstdint>
#include <functional>
#include <span>
#include <string>
#include <vector>

#include "autoseal/core/controller.h"
#include "autoseal/core/controller_config.h"
#include "autoseal/sender/machine_frame.h"
#include "autoseal/sender/machine_session.h"
#include "autoseal/sender/session.h"
#include "autoseal/sim/avr_machine.h"
#include "autoseal/sim/reference_paths.h"
#include "autoseal/testing/recording_observer.h"
#include "autoseal/testing/simulated_line.h"

namespace autoseal::sim::hil {

using AvrLine = sender::testing::SimulatedLine<AvrMachine>;

// The default plant with its travel, switches and hard stops on (homing needs them) and 500 mm
// of Y travel: the paper's 1016-code contour is 437.5 x 450 mm.
inline PlantParams job_plant() {
  PlantParams p;
  p.limits = true;
  p.y.travel_mm = 500.0;
  return p;
}

// The image at 115200 baud on `plant`, behind a clean line.
inline AvrLine make_line(const std::string& elf, const PlantParams& plant = job_plant()) {
  return AvrLine(1, elf, plant, uint32_t{115200});
}

// Where a job starts and how to read the plant in the image's machine frame.
struct JobStart {
  bool ok = false;
  std::string message;  // why not, when !ok
  sender::LatticePoint start;  // START's start point, lattice steps from machine zero
  // Plant encoder minus the image's machine counts, at rest at the start (constant after
  // homing): the plant's count where the image's machine point (x, y) counts is x + offset_x.
  int32_t offset_x = 0;
  int32_t offset_y = 0;
  uint8_t next_seq = 0;  // the job's session goes on from the machine session's seqs
  // The plant encoder where START's start point is.
  int32_t start_count_x() const { return start.x * counts_per_step() + offset_x; }
  int32_t start_count_y() const { return start.y * counts_per_step() + offset_y; }
  static int32_t counts_per_step() { return core::ControllerConfig{}.counts_per_step(); }
};

// The start that puts `codes`' lowest lattice point `margin_mm` inside machine zero on each axis.
inline sender::LatticePoint start_inside(std::span<const DirectionCode> codes,
                                         double margin_mm = 10.0) {
  const double step_mm = core::ControllerConfig{}.step_um / 1000.0;
  const int32_t margin = static_cast<int32_t>(margin_mm / step_mm);
  int32_t x = 0, y = 0, min_x = 0, min_y = 0;
  for (DirectionCode c : codes) {
    const StepDelta d = delta_of(c);
    x += d.dx;
    y += d.dy;
    min_x = std::min(min_x, x);
    min_y = std::min(min_y, y);
  }
  return {margin - min_x, margin - min_y};
}

// Through the real sender's MachineSession: sets the image's travel_x_mm and travel_y_mm to the
// plant's travel, homes, checks that `codes` from `start` stay inside the travel the image
// reports (GET_SETTING), travels there and asks for a STATUS at rest. Fails (ok false, message)
// on any refusal, fault or timeout.
inline JobStart prepare_job(AvrLine& line, std::span<const DirectionCode> codes,
                            sender::LatticePoint start, uint64_t max_ms = 200'000) {
  JobStart js;
  js.start = start;
  const PlantParams& p = line.machine().plant().params();
  sender::testing::RecordingObserver observer;
  sender::MachineSession session(sender::MachineOptions{}, line, observer);
  const auto now = line.now();
  constexpr auto kTravelX = static_cast<uint8_t>(core::SettingId::travel_x_mm);
  constexpr auto kTravelY = static_cast<uint8_t>(core::SettingId::travel_y_mm);
  using sender::MachineOp;
  session.enqueue(MachineOp::set_setting(kTravelX, static_cast<int32_t>(p.x.travel_mm)), now);
  session.enqueue(MachineOp::set_setting(kTravelY, static_cast<int32_t>(p.y.travel_mm)), now);
  // Read back: the session's geometry is the connect's HELLO, from before the SET.
  session.enqueue(sender::MachineOp::get_setting(kTravelX), now);
  session.enqueue(sender::MachineOp::get_setting(kTravelY), now);
  session.enqueue(sender::MachineOp::home(), now);
  const uint64_t begin = line.machine().elapsed_ms();
  // Until homed and idle: then the geometry (with the travel just set) decides the move.
  while (!session.finished() && !session.idle() && line.machine().elapsed_ms() - begin < max_ms) {
    line.step(session);
  }
  if (!session.finished() && session.idle()) {
    sender::MachineGeometry g = *session.geometry();
    g.travel_x_mm = static_cast<uint16_t>(session.setting(kTravelX).value_or(0));
    g.travel_y_mm = static_cast<uint16_t>(session.setting(kTravelY).value_or(0));
    if (const auto exit = sender::first_exit_from_travel(g, codes, 0, start)) {
      js.message = "the path leaves the travel " + g.travel_text() + " at index " +
                   std::to_string(exit->index);
      return js;
    }
    const int32_t cps = g.counts_per_step;
    session.enqueue(sender::MachineOp::move_to(start.x * cps, start.y * cps), line.now());
    session.enqueue(sender::MachineOp::status(), line.now());
    session.close(line.now());
  }
  while (!session.finished() && line.machine().elapsed_ms() - begin < max_ms) line.step(session);
  if (!session.finished() || session.outcome().code != sender::ExitCode::kDone) {
    js.message = "homing and the travel to the start: " +
                 (session.finished() ? session.outcome().message : std::string("timed out"));
    return js;
  }
  const StatusMsg& s = *session.last_status();
  if (s.state != ControllerState::kIdle || (s.flags & kFlagHomed) == 0) {
    js.message = "not homed and idle at the start";
    return js;
  }
  js.offset_x = line.machine().plant().encoder_count(Axis::kX) - s.machine_x_counts;
  js.offset_y = line.machine().plant().encoder_count(Axis::kY) - s.machine_y_counts;
  js.next_seq = session.next_seq();
  js.ok = true;
  return js;
}

// The job's session options after a prepare_job: its seqs go on, and the port is one this run
// already talked through (CONNECT at once).
inline sender::SessionOptions job_options(const JobStart& js) {
  sender::SessionOptions o;
  o.first_seq = js.next_seq;
  o.timing.connect_probe_after = std::chrono::milliseconds(0);
  return o;
}

struct JobRun {
  bool done = false;  // the session's outcome is DONE
  sender::Outcome outcome;
  sender::SessionStats stats;
  std::vector<core::CodeDone> executed;
  uint64_t sim_ms = 0;  // simulated time the job took, connect to the outcome
};

// Runs `codes` from `js` (a prepare_job's) through a StreamSession on `line` until it finishes
// or `max_ms` of simulated time have passed, then `settle_ms` more so the carriage comes to rest.
// `each_ms`, if given, is called after every simulated millisecond of the job.
inline JobRun run_job(AvrLine& line, const std::vector<DirectionCode>& codes, const JobStart& js,
                      uint64_t max_ms, uint32_t settle_ms = 300,
                      const std::function<void(uint64_t ms)>& each_ms = {}) {
  JobRun run;
  line.executed.clear();
  sender::testing::RecordingObserver observer;
  const double step_mm = core::ControllerConfig{}.step_um / 1000.0;  // the image's geometry
  sender::StreamSession session(sender::Job{codes, 0, step_mm, js.start.x, js.start.y},
                                job_options(js), line, observer);
  const uint64_t start = line.machine().elapsed_ms();
  line.run(session, max_ms, each_ms);
  run.outcome = session.outcome();
  run.stats = session.stats();
  run.done = session.finished() && session.outcome().code == sender::ExitCode::kDone;
  run.sim_ms = line.machine().elapsed_ms() - start;
  line.machine().run_ms(settle_ms);
  run.executed = line.executed;
  return run;
}

}  // namespace autoseal::sim::hil
