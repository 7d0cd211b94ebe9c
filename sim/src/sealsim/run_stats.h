// sealsim's stats: what it counts while it runs (codes, jobs and cycle times, following error,
// underruns, faults by name, stops into HOLD and why) and the text it prints at exit, which also
// gathers the other parts' figures (contour error, injected faults, trace rows dropped, the
// machine's own lines). It is not the contour error itself (contour_tracker.h), and it prints
// nothing: the caller puts the text on its output queue.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "autoseal/sim/machine.h"
#include "contour_tracker.h"
#include "fault_schedule.h"
#include "pty_link.h"
#include "table_options.h"

namespace autoseal::sim {

// RUNNING, STOPPING or HOLD: a job is under way.
inline bool in_job(ControllerState state) {
  return state == ControllerState::kRunning || state == ControllerState::kStopping ||
         state == ControllerState::kHold;
}

// The figures of the run that come from outside RunStats, for the text at exit.
struct RunFigures {
  const Machine& machine;
  const ContourTracker& contour;
  const PtyLink& link;
  const FaultSchedule& schedule;
  bool firmware;  // the image in simavr, not the host core
  double speed;
  double wall_s;
  uint64_t trace_rows_dropped;
  uint64_t motion_rows_dropped;
  const MachineFrame& frame;
  TablePoint power_up;                        // table mm
  std::vector<std::string> power_up_faults;  // "X-min never"
};

class RunStats {
 public:
  void code_done() { ++codes_; }
  // Every simulated millisecond, before job_started/job_completed/fault_entered for the same view.
  void observe(const ControllerView& v);
  // Every millisecond of a job: the controller's reference minus its encoders (host core only).
  void sample_following_error(const ControllerView& v, double counts_per_mm);
  void job_started(uint64_t elapsed_ms) { job_start_ms_ = elapsed_ms; }
  void job_completed(uint64_t elapsed_ms);
  void fault_entered(FaultCode fault, InternalFault internal, uint8_t detail);
  // After the last view: a fault whose name never came is "unknown".
  void finish();

  std::string text(const RunFigures& run) const;

 private:
  uint64_t codes_ = 0;
  uint32_t jobs_completed_ = 0;
  uint64_t job_start_ms_ = 0;
  double last_cycle_s_ = 0;
  double total_cycle_s_ = 0;
  double max_error_mm_ = 0;
  double sum_error2_ = 0;
  uint64_t error_samples_ = 0;
  std::optional<uint32_t> session_;
  uint32_t underruns_before_ = 0;  // summed over earlier sessions
  uint32_t underruns_ = 0;         // this session
  uint32_t faults_ = 0;
  std::vector<std::string> fault_names_;
  bool fault_name_pending_ = false;
  HoldReason hold_reason_ = HoldReason::kNone;
  uint32_t watchdog_stops_ = 0;  // the link watchdog stopped a job (HOLD, link lost)
  uint32_t travel_watchdog_stops_ = 0;  // ... a homing, travel move or jog (IDLE, link lost)
  uint32_t host_pauses_ = 0;     // the host paused a job
};

}  // namespace autoseal::sim
