// sealsim's counters and its stats text at exit (see run_stats.h).
#include "run_stats.h"

#include <algorithm>
#include <cmath>
#include <cstdarg>
#include <cstdio>

namespace autoseal::sim {

namespace {

// printf onto the end of `out`.
__attribute__((format(printf, 2, 3))) void appendf(std::string& out, const char* fmt, ...) {
  char line[512];
  va_list args;
  va_start(args, fmt);
  std::vsnprintf(line, sizeof line, fmt, args);
  va_end(args);
  out += line;
}

double rms(double sum2, uint64_t n) { return n ? std::sqrt(sum2 / static_cast<double>(n)) : 0.0; }

unsigned long long ull(uint64_t n) { return static_cast<unsigned long long>(n); }

}  // namespace

void RunStats::observe(const ControllerView& v) {
  if (session_ && v.session_id != *session_) {
    underruns_before_ += underruns_;
    underruns_ = 0;
  }
  session_ = v.session_id;
  if (in_job(v.state)) underruns_ = v.underruns;
  if (fault_name_pending_ && v.fault != FaultCode::kNone) {
    fault_names_.push_back(fault_description(v.fault, v.internal_fault, v.fault_detail));
    fault_name_pending_ = false;
  }
  if (v.hold_reason != hold_reason_) {
    if (v.hold_reason == HoldReason::kLinkLost) {
      ++(in_job(v.state) ? watchdog_stops_ : travel_watchdog_stops_);
    }
    if (v.hold_reason == HoldReason::kHostPause) ++host_pauses_;
    hold_reason_ = v.hold_reason;
  }
}

void RunStats::sample_following_error(const ControllerView& v, double counts_per_mm) {
  if (!v.following_error_x_counts) return;
  const double e = std::hypot(*v.following_error_x_counts, *v.following_error_y_counts) / counts_per_mm;
  max_error_mm_ = std::max(max_error_mm_, e);
  sum_error2_ += e * e;
  ++error_samples_;
}

void RunStats::job_completed(uint64_t elapsed_ms) {
  ++jobs_completed_;
  last_cycle_s_ = static_cast<double>(elapsed_ms - job_start_ms_) / 1000.0;
  total_cycle_s_ += last_cycle_s_;
}

void RunStats::fault_entered(FaultCode fault, InternalFault internal, uint8_t detail) {
  ++faults_;
  fault_name_pending_ = fault == FaultCode::kNone;
  if (!fault_name_pending_) fault_names_.push_back(fault_description(fault, internal, detail));
}

void RunStats::finish() {
  if (fault_name_pending_) fault_names_.push_back("unknown");
  fault_name_pending_ = false;
}

std::string RunStats::text(const RunFigures& run) const {
  const Machine& machine = run.machine;
  const ControllerView v = machine.view();
  const LinkCounters& link = v.link;
  std::string out = "sealsim stats\n";
  appendf(out, "  controller:          %s\n", machine.description().c_str());
  appendf(out, "  codes executed:      %llu\n", ull(codes_));
  appendf(out, "  jobs completed:      %u\n", jobs_completed_);
  appendf(out, "  cycle time:          %.3f s (last job), %.3f s (all jobs)\n", last_cycle_s_,
          total_cycle_s_);
  if (run.firmware) {
    out += "  following error:     n/a (inside the image; see contour error)\n";
  } else {
    appendf(out, "  following error:     max %.4f mm, rms %.4f mm (controller reference vs encoders)\n",
            max_error_mm_, rms(sum_error2_, error_samples_));
  }
  appendf(out, "  contour error:       max %.4f mm, rms %.4f mm (carriage vs planned lattice path)\n",
          run.contour.max_mm(), run.contour.rms_mm());
  appendf(out, "  underruns:           %u\n", underruns_before_ + underruns_);
  appendf(out, "  faults:              %u", faults_);
  for (const std::string& name : fault_names_) appendf(out, " [%s]", name.c_str());
  appendf(out, "\n  holds:               %u by the link watchdog, %u paused by the host\n",
          watchdog_stops_, host_pauses_);
  appendf(out, "  travel stops:        %u by the link watchdog (homing, travel moves, jogs)\n",
          travel_watchdog_stops_);
  appendf(out, "  resets injected:     %u\n", run.schedule.resets());
  const AutoReset& dtr = run.link.auto_reset();
  appendf(out, "  resets on open:      %u of %u opens%s\n", dtr.resets(), dtr.opens(),
          dtr.modelled() ? "" : " (--no-reset-on-open)");
  if (run.link.sign_on_reset().resets() > 0) {
    appendf(out, "  resets by a sign-on: %u (avrdude's STK500v2 sign-on, as its DTR pulse)\n",
            run.link.sign_on_reset().resets());
  }
  appendf(out, "  hangs injected:      %u\n", run.schedule.hangs());
  if (run.schedule.estop_at_s()) {
    appendf(out, "  e-stop pressed:      at %.3f s\n", *run.schedule.estop_at_s());
  } else {
    out += "  e-stop pressed:      never\n";
  }
  appendf(out, "  link (%s): frames ok %u, crc errors %u, framing errors %u, "
          "duplicates %u, naks %u, uart overruns %u, uart frame errors %u\n",
          run.firmware ? "last STATUS" : "this session", link.frames_ok, link.crc_errors,
          link.framing_errors, link.duplicates, link.naks_sent, link.uart_overruns,
          link.uart_frame_errors);
  const FaultCounts& ri = run.link.injected_to_controller();
  const FaultCounts& ti = run.link.injected_to_host();
  appendf(out, "  injected to controller: corrupted %llu, dropped %llu, duplicated %llu, bursts %llu\n",
          ull(ri.corrupted), ull(ri.dropped), ull(ri.duplicated), ull(ri.bursts));
  appendf(out, "  injected to host:       corrupted %llu, dropped %llu, duplicated %llu, bursts %llu\n",
          ull(ti.corrupted), ull(ti.dropped), ull(ti.duplicated), ull(ti.bursts));
  appendf(out, "  drive at exit:       x %d, y %d (0: motor off)\n", machine.drive_x(),
          machine.drive_y());
  // Machine coordinates: what the controller says, and where the carriage really is.
  if (v.counts_per_step != 0) {
    appendf(out, "  machine position:    X %.3f mm, Y %.3f mm (controller, %s)\n",
            machine_mm(v, v.machine_x_counts), machine_mm(v, v.machine_y_counts),
            v.homed ? "homed" : "not homed: from the power-up position");
  }
  const Plant& plant = machine.plant();
  const TablePoint at = run.frame.machine_mm(plant.position_mm(Axis::kX), plant.position_mm(Axis::kY));
  appendf(out, "  carriage:            X %.3f mm, Y %.3f mm (plant, machine mm; powered up at table "
          "X %.3f, Y %.3f mm)\n", at.x_mm, at.y_mm, run.power_up.x_mm, run.power_up.y_mm);
  if (run.frame.limits) {
    std::string pressed;
    for (int i = 0; i < kLimitSwitchCount; ++i) {
      const auto s = static_cast<LimitSwitch>(i);
      if (plant.limit_input(s)) pressed += std::string(pressed.empty() ? "" : ", ") + switch_name(s);
    }
    appendf(out, "  table:               travel %u x %u mm (controller), limits on, switches reading "
            "pressed: %s\n", v.travel_x_mm, v.travel_y_mm, pressed.empty() ? "none" : pressed.c_str());
  } else {
    out += "  table:               limits off (no travel, stops or switches in the plant)\n";
  }
  std::string faults;
  for (const std::string& f : run.power_up_faults) faults += (faults.empty() ? "" : "; ") + f + " from power-up";
  for (const std::string& f : run.schedule.switch_faults_injected()) faults += (faults.empty() ? "" : "; ") + f;
  appendf(out, "  switch faults:       %s\n", faults.empty() ? "none" : faults.c_str());
  appendf(out, "  last job ended:      %s\n", job_end_name(v.job_end));
  for (const std::string& line : machine.extra_stats()) out += "  " + line + "\n";
  if (run.trace_rows_dropped != 0) {
    appendf(out, "  trace:               %llu rows dropped: the trace file or pipe was not read\n",
            ull(run.trace_rows_dropped));
  }
  if (run.motion_rows_dropped != 0) {
    appendf(out, "  motion trace:        %llu rows dropped: the file or pipe was not read\n",
            ull(run.motion_rows_dropped));
  }
  appendf(out, "  simulated time:      %.3f s in %.3f s wall (speed %.1f, reached %.1f)\n",
          machine.time_s(), run.wall_s, run.speed,
          run.wall_s > 0 ? machine.time_s() / run.wall_s : 0.0);
  return out;
}

}  // namespace autoseal::sim
