// Benchmark (not a test): runs the paper-sized closed contour (1016 codes) through the firmware
// core on the simulated plant, streamed over the protocol by the real sender library
// (StreamSession, in simulated time), once with blended motion and once stop-and-go per code (the
// paper's controller: each code drives the motors, stops, then the next). Prints cycle time,
// contour error, and the ratio to the physical bounds: the path at the carriage's no-load speed,
// each code's longest axis at it, and the path at the bead speed with the ramps up to it and
// down from it at the path acceleration (issue 12's bound). The machine is prepared for each run as
// sealsend does (the sender library's MachineSession: HOME, MOVE_TO the job's start, which
// centres the contour in the travel); only the job itself is timed. The contour spans
// 437.5 x 450 mm, so the table's Y travel is 500 mm unless a config file sets it.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "autoseal/core/controller_config.h"
#include "autoseal/sim/reference_paths.h"
#include "autoseal/sim/sim_config.h"
#include "autoseal/sim/sim_machine.h"
#include "autoseal/testing/recording_observer.h"
#include "autoseal/testing/simulated_line.h"

namespace {

using autoseal::sim::Axis;

struct Run {
  bool ok = false;
  std::string error;
  double cycle_s = 0;
  double max_contour_mm = 0;
  double rms_contour_mm = 0;
  double end_error_mm = 0;
  unsigned underruns = 0;
};

// Distance from p to the polyline of lattice points near `hint` (the path is short-range local).
double contour_error(const std::vector<autoseal::sim::StepPoint>& path, double step_mm, double x,
                     double y, size_t hint) {
  double best = 1e9;
  const size_t lo = hint > 3 ? hint - 3 : 0;
  const size_t hi = std::min(path.size() - 1, hint + 3);
  for (size_t i = lo; i < hi; ++i) {
    const double ax = path[i].x * step_mm, ay = path[i].y * step_mm;
    const double bx = path[i + 1].x * step_mm, by = path[i + 1].y * step_mm;
    const double dx = bx - ax, dy = by - ay;
    const double len2 = dx * dx + dy * dy;
    double t = len2 > 0 ? ((x - ax) * dx + (y - ay) * dy) / len2 : 0;
    t = std::clamp(t, 0.0, 1.0);
    best = std::min(best, std::hypot(x - (ax + t * dx), y - (ay + t * dy)));
  }
  return best;
}

Run run(const autoseal::sim::SimConfig& config, const std::vector<autoseal::DirectionCode>& codes,
        autoseal::sender::LatticePoint start) {
  autoseal::sender::testing::SimulatedLine<autoseal::sim::SimMachine> line(
      1, config.plant, config.controller, uint32_t{115200}, uint64_t{1});
  autoseal::sender::testing::RecordingObserver observer;
  autoseal::sender::Job job{codes, 0, config.controller.step_um / 1000.0};
  job.start_x_steps = start.x;
  job.start_y_steps = start.y;
  const auto prepared = autoseal::sender::testing::prepare_job(line, job, 1);
  if (prepared.outcome.code != autoseal::sender::ExitCode::kDone) {
    Run failed;
    failed.error = "preparing the job (HOME, MOVE_TO the start): " + prepared.outcome.message;
    return failed;
  }
  autoseal::sender::StreamSession session(job, prepared.options, line, observer);
  const auto& machine = line.machine();
  const auto path = autoseal::sim::lattice_points(codes);
  const double step_mm = config.controller.step_um / 1000.0;
  const double counts_per_mm = config.plant.x.counts_per_rev / config.plant.x.lead_mm;
  Run r;
  double sum2 = 0;
  uint64_t samples = 0;
  uint64_t start_ms = 0;
  bool started = false;
  line.run(session, 3'600'000, [&](uint64_t) {
    const auto& c = machine.controller();
    if (!started && c.state() == autoseal::ControllerState::kRunning) {
      started = true;
      start_ms = machine.elapsed_ms();
    }
    if (started && c.state() == autoseal::ControllerState::kRunning) {
      const double x = c.measured_x() / counts_per_mm;
      const double y = c.measured_y() / counts_per_mm;
      const double e = contour_error(path, step_mm, x, y, c.queue().done_index());
      r.max_contour_mm = std::max(r.max_contour_mm, e);
      sum2 += e * e;
      ++samples;
      r.underruns = c.underruns();
    }
  });
  r.ok = session.finished() && session.outcome().code == autoseal::sender::ExitCode::kDone;
  r.error = session.finished() ? (r.ok ? "" : session.outcome().message) : "timed out";
  r.cycle_s = static_cast<double>(machine.elapsed_ms() - start_ms) / 1000.0;
  r.rms_contour_mm = samples ? std::sqrt(sum2 / static_cast<double>(samples)) : 0;
  const auto& c = machine.controller();
  r.end_error_mm = std::hypot(c.measured_x(), c.measured_y()) / counts_per_mm;
  return r;
}

struct Bounds {
  double no_load_s;  // the path at the no-load speed
  double axis_s;     // every code's longest axis at the no-load speed
  double bead_s;     // the path at the bead speed, and its ramps
};

void print(const char* name, const Run& r, const Bounds& b) {
  if (!r.ok) {
    std::printf("%-22s FAILED: %s\n", name, r.error.c_str());
    return;
  }
  std::printf("%-22s cycle %8.2f s  contour max %.3f mm rms %.3f mm  end error %.3f mm  "
              "underruns %u  cycle/bound %.2f (per-axis bound %.2f, bead-speed bound %.3f)\n",
              name, r.cycle_s, r.max_contour_mm, r.rms_contour_mm, r.end_error_mm, r.underruns,
              r.cycle_s / b.no_load_s, r.cycle_s / b.axis_s, r.cycle_s / b.bead_s);
}

}  // namespace

int main(int argc, char** argv) {
  autoseal::sim::SimConfig config;
  try {
    if (argc > 1) autoseal::sim::load_sim_config(argv[1], config);
    // The table with its travel, stops and switches (homing needs them); Y 500 mm for the
    // contour's 450 mm unless the file set a Y travel.
    config.plant.limits = true;
    if (!config.was_set("y.travel_mm") && !config.was_set("controller.travel_y_mm")) {
      config.plant.y.travel_mm = 500.0;
      config.controller.travel_y_mm = 500;
    }
    autoseal::sim::reconcile_travel(config);
    // Powered up near machine zero, not on the min switch (unless the file says where).
    if (!config.was_set("x.start_mm")) config.plant.x.start_mm = 30.0;
    if (!config.was_set("y.start_mm")) config.plant.y.start_mm = 20.0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "controller_bench: %s\n", e.what());
    return 2;
  }
  const auto codes = autoseal::sim::closed_contour(1016);
  const double step_mm = config.controller.step_um / 1000.0;
  double length_mm = 0;
  for (const auto code : codes) {
    const auto d = autoseal::delta_of(code);
    length_mm += std::hypot(d.dx, d.dy) * step_mm;
  }
  const double v_nl = autoseal::sim::no_load_speed_mm_s(config.plant, Axis::kX);
  const double bound_s = length_mm / v_nl;
  // Each axis moves at most v_nl, and every code moves some axis one full step.
  const double axis_bound_s = static_cast<double>(codes.size()) * step_mm / v_nl;
  // The bead speed (the path's cruise speed) and the path acceleration, in mm: ramping up from
  // rest and down to it at `a` takes v / a longer than the same stretch at v.
  const autoseal::core::ControllerConfig& cc = config.controller;
  const double bead_mm_s = autoseal::core::mm_s_of_speed_q8(cc.cruise_speed_q8, cc);
  // A Q8 speed in mm/s is counts a tick; the acceleration's, counts a tick per tick: times the
  // ticks per second it is mm/s^2.
  const double accel_mm_s2 =
      autoseal::core::mm_s_of_speed_q8(cc.accel_q8, cc) * (1e6 / autoseal::core::kControlPeriodUs);
  const Bounds bounds{bound_s, axis_bound_s, length_mm / bead_mm_s + bead_mm_s / accel_mm_s2};
  std::printf("closed contour: %zu codes, %.1f mm; no-load carriage speed %.2f mm/s\n",
              codes.size(), length_mm, v_nl);
  std::printf("physical bound (path length / no-load speed) %.2f s; per-axis bound %.2f s; "
              "bead-speed bound %.2f s (path length / bead speed %.2f mm/s, plus the ramps at "
              "%.0f mm/s^2)\n",
              bound_s, axis_bound_s, bounds.bead_s, bead_mm_s, accel_mm_s2);
  // The contour centred in the travel: where code 0 starts, steps from machine zero.
  const auto points = autoseal::sim::lattice_points(codes);
  int min_x = 0, max_x = 0, min_y = 0, max_y = 0;
  for (const auto& p : points) {
    min_x = std::min(min_x, p.x);
    max_x = std::max(max_x, p.x);
    min_y = std::min(min_y, p.y);
    max_y = std::max(max_y, p.y);
  }
  const int travel_x_steps = static_cast<int>(config.controller.travel_x_mm / step_mm);
  const int travel_y_steps = static_cast<int>(config.controller.travel_y_mm / step_mm);
  if (max_x - min_x > travel_x_steps || max_y - min_y > travel_y_steps) {
    std::fprintf(stderr, "controller_bench: the contour (%g x %g mm) does not fit the travel %u x %u mm\n",
                 (max_x - min_x) * step_mm, (max_y - min_y) * step_mm,
                 unsigned{config.controller.travel_x_mm}, unsigned{config.controller.travel_y_mm});
    return 2;
  }
  const autoseal::sender::LatticePoint start{(travel_x_steps - (max_x - min_x)) / 2 - min_x,
                                             (travel_y_steps - (max_y - min_y)) / 2 - min_y};
  std::printf("contour %.1f x %.1f mm, started at (%.2f, %.2f) mm in the %u x %u mm travel, homed first\n",
              (max_x - min_x) * step_mm, (max_y - min_y) * step_mm, start.x * step_mm, start.y * step_mm,
              unsigned{config.controller.travel_x_mm}, unsigned{config.controller.travel_y_mm});
  const Run blended = run(config, codes, start);
  print("blended (autoseal)", blended, bounds);
  autoseal::sim::SimConfig stop_and_go = config;
  stop_and_go.controller.blend = false;
  const Run baseline = run(stop_and_go, codes, start);
  print("stop-and-go (paper)", baseline, bounds);
  if (blended.ok && baseline.ok) {
    std::printf("speed-up over stop-and-go: %.2fx\n", baseline.cycle_s / blended.cycle_s);
  }
  return blended.ok && baseline.ok ? 0 : 1;
}
