// A whole job run in process on the image in simavr: the real sender library (StreamSession)
// talks to AvrMachine over the simulated line of tests/support, in simulated time. Used by the
// HIL tests and hil_figures.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "autoseal/core/controller.h"
#include "autoseal/core/controller_config.h"
#include "autoseal/sender/session.h"
#include "autoseal/sim/avr_machine.h"
#include "autoseal/testing/recording_observer.h"
#include "autoseal/testing/simulated_line.h"

namespace autoseal::sim::hil {

using AvrLine = sender::testing::SimulatedLine<AvrMachine>;

// The image at 115200 baud on the default plant, behind a clean line.
inline AvrLine make_line(const std::string& elf) {
  return AvrLine(1, elf, PlantParams{}, uint32_t{115200});
}

struct JobRun {
  bool done = false;  // the session's outcome is DONE
  sender::Outcome outcome;
  sender::SessionStats stats;
  std::vector<core::CodeDone> executed;
  uint64_t sim_ms = 0;  // simulated time the job took, connect to the outcome
};

// Runs `codes` through a StreamSession on `line` until it finishes or `max_ms` of simulated time
// have passed, then `settle_ms` more so the carriage comes to rest.
inline JobRun run_job(AvrLine& line, const std::vector<DirectionCode>& codes, uint64_t max_ms,
                      uint32_t settle_ms = 300) {
  JobRun run;
  line.executed.clear();
  sender::testing::RecordingObserver observer;
  const double step_mm = core::ControllerConfig{}.step_um / 1000.0;  // the image's geometry
  sender::StreamSession session(sender::Job{codes, 0, step_mm}, sender::SessionOptions{}, line,
                                observer);
  const uint64_t start = line.machine().elapsed_ms();
  line.run(session, max_ms);
  run.outcome = session.outcome();
  run.stats = session.stats();
  run.done = session.finished() && session.outcome().code == sender::ExitCode::kDone;
  run.sim_ms = line.machine().elapsed_ms() - start;
  line.machine().run_ms(settle_ms);
  run.executed = line.executed;
  return run;
}

}  // namespace autoseal::sim::hil
