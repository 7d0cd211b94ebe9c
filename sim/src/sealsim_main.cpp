// sealsim: the firmware core on the host, driving the plant model, served on a pseudo-tty so the
// real sender talks to it unchanged. First stdout line: the pty's slave path. This file is the
// options and the simulation loop that ties sealsim's parts together (sim/src/sealsim/: the pty
// link, the code trace, the contour tracker, the stats, the fault schedule, the pacer); it moves,
// measures, traces and injects nothing itself. Everything it prints goes through an OutputQueue,
// so no reader of stdout or of the trace can stall the loop; it waits for them only at exit.
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <memory>
#include <optional>
#include <random>
#include <stdexcept>
#include <string>
#include <tuple>
#include <vector>

#include <CLI/CLI.hpp>

#include "autoseal/output_queue.h"
#include "autoseal/sim/fault_injector.h"
#include "autoseal/sim/machine.h"
#include "autoseal/sim/path_plot.h"
#include "autoseal/sim/sim_config.h"
#ifdef AUTOSEAL_HAVE_SIMAVR
#include "autoseal/sim/firmware_machine.h"
#endif
#include "sealsim/code_trace.h"
#include "sealsim/contour_tracker.h"
#include "sealsim/eeprom_store.h"
#include "sealsim/fault_schedule.h"
#include "sealsim/bead_recorder.h"
#include "sealsim/motion_trace.h"
#include "sealsim/pacer.h"
#include "sealsim/pty_link.h"
#include "sealsim/run_stats.h"
#include "sealsim/table_options.h"

namespace {

using namespace autoseal;
using Clock = std::chrono::steady_clock;

volatile std::sig_atomic_t g_stop_signal = 0;
void on_signal(int sig) { g_stop_signal = sig; }

// sealsim's stdout and stderr carry only what must arrive (the pty path, the stats), written once;
// the bound is for the rule, not for the volume.
constexpr size_t kConsoleQueueBytes = 64 * 1024;

struct Options {
  std::string link;
  uint32_t baud = 115200;
  std::string trace;
  std::string motion_trace;
  uint64_t motion_period_ms = sim::MotionTrace::kDefaultPeriodMs;
  std::vector<std::string> plots;
  std::string bead_csv;
  std::string bead_plot;
  std::string power_up;                   // "X,Y" table mm; empty: the config's, or mid-travel
  std::string travel;                     // "X,Y" mm; empty: the config's, or the defaults
  std::vector<std::string> switch_faults;  // SWITCH=KIND[@S]
  std::string config;
  std::string firmware;  // sealfw.elf: run the image in simavr instead of the host core
  std::string bootloader;           // the boot section's .hex: a Mega with its bootloader
  std::vector<std::string> images;  // sealfw.elf builds that may be flashed through it
  // The controller is a simulated ATmega2560 (an image, a bootloader, or both).
  bool on_chip() const { return !firmware.empty() || !bootloader.empty(); }
  std::string eeprom;    // the EEPROM's file; "": the default path, "none": none
  double speed = 1.0;
  bool exit_after_job = false;
  bool no_reset_on_open = false;  // no DTR auto-reset of the board (pty_link.h's AutoReset)
  uint64_t seed = 0;
  sim::FaultRates rx;  // host -> controller
  sim::FaultRates tx;  // controller -> host
  sim::FaultPlan plan;
};

// The controller: the image in simavr (--firmware) or the host core, whose link watchdog is
// scaled by --speed.
std::unique_ptr<sim::Machine> make_machine(const Options& opt, sim::SimConfig& config,
                                           const std::vector<std::string>& controller_keys,
                                           uint64_t seed) {
  if (opt.on_chip()) {
#ifdef AUTOSEAL_HAVE_SIMAVR
    if (!controller_keys.empty()) {
      std::string list;
      for (const std::string& k : controller_keys) list += "\n  " + k;
      throw std::runtime_error(
          "--firmware: controller parameters are compiled into the image and cannot be set from "
          "--config (only plant keys can); remove these lines or rebuild the image:" + list);
    }
    const core::ControllerConfig image;  // the image's compiled-in defaults
    if (config.controller.travel_x_mm != image.travel_x_mm ||
        config.controller.travel_y_mm != image.travel_y_mm) {
      throw std::runtime_error(
          "--firmware: the image's travel setting is " + std::to_string(image.travel_x_mm) + " x " +
          std::to_string(image.travel_y_mm) + " mm (its defaults), the simulated table's " +
          std::to_string(config.controller.travel_x_mm) + " x " +
          std::to_string(config.controller.travel_y_mm) +
          " mm: give the table the image's travel (x.travel_mm, y.travel_mm, --travel)");
    }
    return sim::make_firmware_machine({opt.firmware, opt.bootloader, opt.images}, config.plant,
                                      opt.baud);
#else
    (void)controller_keys;
    throw std::runtime_error("--firmware: this sealsim was built without simavr/libelf");
#endif
  }
  if (opt.plan.hang_at_index) {
    throw std::runtime_error("--hang-at-index needs --firmware: the host core has no watchdog");
  }
  // The link watchdog faces the outside world: stretched by --speed so it stays 500 ms (or as
  // set) of wall-clock time for a sender that paces its heartbeats in real time. The setting
  // itself (what GET_SETTING and the EEPROM see) stays as it is.
  return sim::make_host_machine(config.plant, config.controller, opt.baud, seed, opt.speed);
}

// The table as the options and the config say: limits on unless the config turns them off.
struct Table {
  sim::MachineFrame frame;
  sim::TablePoint power_up;                   // table mm
  std::vector<std::string> power_up_faults;  // "X-min never"
};

Table set_up(const Options& opt, sim::SimConfig& config, sim::FaultPlan& plan) {
  std::optional<sim::TablePoint> power_up;
  if (!opt.power_up.empty()) power_up = sim::parse_xy(opt.power_up, "--power-up");
  if (!opt.travel.empty()) {
    const sim::TablePoint t = sim::parse_xy(opt.travel, "--travel");
    for (const auto& [value, plant_key, controller_key] :
         {std::tuple{t.x_mm, "x.travel_mm", "travel_x_mm"}, std::tuple{t.y_mm, "y.travel_mm", "travel_y_mm"}}) {
      if (sim::set_controller_param(config.controller, controller_key, value) != sim::ParamResult::kSet) {
        throw std::runtime_error("--travel " + opt.travel + ": " + plant_key +
                                 " is not a whole number of mm in 10 .. 2000");
      }
      for (auto& [key, where] : config.keys_set) {
        if (key == plant_key || key == std::string("controller.") + controller_key) {
          throw std::runtime_error("--travel " + opt.travel + " and " + where + ": " + key +
                                   ": give the travel once, in the file or with --travel");
        }
      }
      config.keys_set.emplace_back(std::string("controller.") + controller_key, "--travel");
    }
  }
  std::vector<sim::SwitchFaultOption> faults;
  Table table;
  for (const std::string& text : opt.switch_faults) {
    const sim::SwitchFaultOption f = sim::parse_switch_fault(text);
    faults.push_back(f);
    if (f.at_s) {
      plan.switch_faults.push_back({f.which, f.fault, *f.at_s});
    } else {
      table.power_up_faults.push_back(std::string(sim::switch_name(f.which)) + " " +
                                      sim::switch_fault_option_name(f.fault));
    }
  }
  if (opt.on_chip() && !plan.switch_faults.empty()) {
    throw std::runtime_error(
        "--switch-fault with a time (@S) needs the host core; with --firmware give the fault from "
        "power-up (SWITCH=KIND)");
  }
  if (!config.plant.limits && !faults.empty()) {
    throw std::runtime_error("--switch-fault: the plant's limits are off (limits = 0): it has no switches");
  }
  sim::set_up_table(config, power_up, faults);
  table.frame = sim::machine_frame(config);
  table.power_up = {config.plant.x.start_mm, config.plant.y.start_mm};
  return table;
}

sim::PlotTable plot_table(const sim::MachineFrame& f, const sim::ControllerView& v) {
  const double tx = v.travel_x_mm, ty = v.travel_y_mm;
  sim::PlotTable t{tx, ty, f.x.min_stop_mm, f.x.max_stop_mm, f.y.min_stop_mm, f.y.max_stop_mm, {}};
  t.switches = {{"X-min", {f.x.min_switch_mm, ty / 2}, true, true},
                {"X-max", {f.x.max_switch_mm, ty / 2}, true, false},
                {"Y-min", {tx / 2, f.y.min_switch_mm}, false, true},
                {"Y-max", {tx / 2, f.y.max_switch_mm}, false, false}};
  return t;
}

bool travel_move(ControllerState s) {
  return s == ControllerState::kHoming || s == ControllerState::kMoving || s == ControllerState::kJogging;
}

// The bead's files are written at exit: a path that cannot be written is refused before anything
// is simulated (the file is created now, and written over at exit).
void check_bead_outputs(const Options& opt) {
  const auto creatable = [](const std::string& path, const char* option) {
    std::FILE* f = std::fopen(path.c_str(), "a");
    if (f == nullptr) {
      throw std::runtime_error(std::string(option) + " " + path + ": cannot write there (" +
                               std::strerror(errno) + ")");
    }
    std::fclose(f);
  };
  if (!opt.bead_csv.empty()) creatable(opt.bead_csv, "--bead");
  if (!opt.bead_plot.empty()) {
    const std::string& p = opt.bead_plot;
    if (p.size() < 4 || p.compare(p.size() - 4, 4, ".png") != 0) {
      throw std::runtime_error("--bead-plot " + p + ": the plot is a PNG file, give a path ending in .png");
    }
    creatable(p, "--bead-plot");
  }
}

int run(Options opt) {
  check_bead_outputs(opt);
  struct sigaction sa{};
  sa.sa_handler = on_signal;
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);

  sim::SimConfig config;
  config.plant.limits = true;  // sealsim's table has its travel, stops and switches
  std::vector<std::string> controller_keys;
  if (!opt.config.empty()) sim::load_sim_config(opt.config, config, &controller_keys);
  const Table table = set_up(opt, config, opt.plan);
  const uint64_t seed = opt.seed != 0 ? opt.seed : std::random_device{}();
  std::unique_ptr<sim::Machine> machine = make_machine(opt, config, controller_keys, seed);
  sim::EepromStore eeprom(opt.eeprom, *machine);  // the saved settings, before the first step
  const sim::ControllerView booted = machine->view();
  if (config.plant.limits && booted.travel_x_mm != 0 &&
      (booted.travel_x_mm != config.controller.travel_x_mm ||
       booted.travel_y_mm != config.controller.travel_y_mm)) {
    std::fprintf(stderr,
                 "sealsim: warning: the controller's travel setting is %u x %u mm (%s), the "
                 "simulated table's %u x %u mm\n",
                 booted.travel_x_mm, booted.travel_y_mm, settings_origin_name(booted.settings_origin),
                 config.controller.travel_x_mm, config.controller.travel_y_mm);
  }

  OutputQueue console(kConsoleQueueBytes);
  // The link exists before the path is announced, so a reader of the first line can use either.
  sim::PtyLink link(opt.link, opt.rx, opt.tx, seed, !opt.no_reset_on_open, !opt.bootloader.empty());
  console.keep(STDOUT_FILENO, link.slave_path() + "\n");
  sim::CodeTrace trace(opt.trace);
  sim::MotionTrace motion(opt.motion_trace, opt.motion_period_ms);

  // With --firmware these are the image's compiled-in defaults, the same ControllerConfig.
  const double step_mm = config.controller.step_um / 1000.0;
  // The carriage in machine mm (the plant's table mm less machine zero's).
  const auto carriage_mm = [&] {
    const sim::Plant& p = machine->plant();
    const sim::TablePoint at = table.frame.machine_mm(p.position_mm(sim::Axis::kX),
                                                      p.position_mm(sim::Axis::kY));
    return sim::PlotPoint{at.x_mm, at.y_mm};
  };

  sim::RunStats stats;
  // The bead is laid at the path's cruise speed.
  const double bead_mm_s = core::mm_s_of_speed_q8(config.controller.cruise_speed_q8, config.controller);
  sim::BeadRecorder bead(config.plant.dispenser, bead_mm_s);
  sim::PathPlot plot;
  sim::ContourTracker contour;
  sim::FaultSchedule schedule(opt.plan);
  // The job being plotted: its start lattice point comes from its first code (the target less
  // the code's step), so the planned path is right whatever origin the controller's targets have;
  // a homed controller's targets are steps from machine zero.
  struct JobPlot {
    bool first_code = true;
    bool homed = false;
    sim::PlotPoint carriage_at_start{0, 0};
    core::LatticePoint start{0, 0};
  } job_plot;
  const auto planned_point = [&](core::LatticePoint p) {
    if (job_plot.homed) return sim::PlotPoint{p.x * step_mm, p.y * step_mm};
    return sim::PlotPoint{job_plot.carriage_at_start.x_mm + (p.x - job_plot.start.x) * step_mm,
                          job_plot.carriage_at_start.y_mm + (p.y - job_plot.start.y) * step_mm};
  };
  machine->set_code_done([&](const core::CodeDone& done) {
    stats.code_done();
    const sim::PlotPoint at = carriage_mm();
    trace.row(done, at.x_mm, at.y_mm, machine->time_s(), machine->view().session_id);
    if (job_plot.first_code) {
      const StepDelta d = delta_of(done.code);
      job_plot.start = {done.target.x - d.dx, done.target.y - d.dy};
      job_plot.first_code = false;
      if (!plot.planned.empty()) plot.planned.back().push_back(planned_point(job_plot.start));
    }
    if (!plot.planned.empty()) plot.planned.back().push_back(planned_point(done.target));
    contour.code_done({(done.target.x - job_plot.start.x) * step_mm,
                       (done.target.y - job_plot.start.y) * step_mm});
    bead.code_done(job_plot.start, done.target);
    schedule.code_done(done.index, *machine);
  });

  int exit_code = 0;
  bool finished = false;
  // After the job ends (--exit-after-job), keep serving until the host has closed the port (so
  // its last STATUS, and the reply to any command it retries, reach it), at most 5 s of wall time.
  // Closing the pty any earlier loses what the host has not read yet.
  std::optional<Clock::time_point> finishing_since;
  const auto finish = [&] {
    if (!finishing_since) {
      finishing_since = Clock::now();
      link.release_slave();
    }
  };
  ControllerState previous = machine->view().state;
  // The board just reset (an open, avrdude's sign-on, an injected reset): no job is being traced.
  const auto rebooted = [&] {
    contour.stop();
    previous = machine->view().state;
  };
  bool in_travel_move = false;
  const auto wall_start = Clock::now();
  sim::Pacer pacer(opt.speed, wall_start);

  while (!finished && g_stop_signal == 0) {
    const auto now = Clock::now();
    const double wall_dt = pacer.wall_dt(now);
    if (link.reset_on_open()) {
      // Before the host's first bytes, which then reach the rebooted controller.
      machine->reset(ResetCause::kExternal);
      rebooted();
    }
    if (link.to_controller(*machine, wall_dt, !finishing_since)) rebooted();  // avrdude's sign-on
    machine->step();
    eeprom.poll(*machine);
    link.to_host(*machine, wall_dt, !finishing_since);
    schedule.tick(*machine);

    const sim::ControllerView v = machine->view();
    const uint64_t ms = machine->elapsed_ms();
    stats.observe(v);
    const sim::PlotPoint at = carriage_mm();
    motion.sample(ms, at.x_mm, at.y_mm, v.state, machine->valve_open(), machine->nozzle_down());
    bead.sample(static_cast<double>(ms) / 1000.0, machine->valve_open(), {at.x_mm, at.y_mm});
    if (sim::in_job(v.state) && contour.active()) {
      contour.sample(at);
      stats.sample_following_error(v, config.controller.counts_per_rev /
                                          (config.controller.lead_um / 1000.0));
      if (ms % 5 == 0 && !plot.executed.empty()) plot.executed.back().push_back(at);
    }
    // Travel moves, homing and jogs: one polyline each, sampled every 10 ms and at both ends.
    if (travel_move(v.state)) {
      if (!in_travel_move) plot.travel.emplace_back();
      if (!in_travel_move || ms % 10 == 0) plot.travel.back().push_back(at);
      in_travel_move = true;
    } else if (in_travel_move) {
      plot.travel.back().push_back(at);
      in_travel_move = false;
    }
    if (v.state != previous) {
      if (previous == ControllerState::kIdle && v.state == ControllerState::kRunning) {
        stats.job_started(ms);
        job_plot = JobPlot{true, v.homed, at, {0, 0}};
        plot.planned.emplace_back();
        plot.executed.push_back({at});
        contour.start(at);
        bead.job_started(static_cast<double>(ms) / 1000.0, {at.x_mm, at.y_mm});
      }
      if (!sim::in_job(v.state)) {
        contour.stop();
        bead.job_ended();
      }
      if (v.state == ControllerState::kFault) {
        stats.fault_entered(v.fault, v.internal_fault, v.fault_detail);
        if (opt.exit_after_job) {
          exit_code = 1;
          finish();
        }
      }
      if (v.state == ControllerState::kIdle && previous != ControllerState::kFault &&
          sim::in_job(previous) && v.done_index == v.end_index && v.end_index != 0) {
        stats.job_completed(ms);
        if (opt.exit_after_job) finish();
      }
      previous = v.state;
    }
    if (finishing_since) {
      if (link.host_closed() || now - *finishing_since >= std::chrono::seconds(5)) finished = true;
    }
    if (schedule.inject_due(*machine)) rebooted();
    pacer.wait_until_due(machine->elapsed_ms(), link.fd());
  }
  stats.finish();
  eeprom.close(*machine);

  link.remove_symlink();
  trace.close();
  motion.close();
  const sim::ControllerView last = machine->view();
  if (config.plant.limits) {
    sim::ControllerView travel = last;
    if (travel.travel_x_mm == 0) {  // the image never spoke: the table's
      travel.travel_x_mm = config.controller.travel_x_mm;
      travel.travel_y_mm = config.controller.travel_y_mm;
    }
    plot.table = plot_table(table.frame, travel);
  }
  for (const std::string& path : opt.plots) sim::write_plot(plot, path);
  if (!opt.bead_csv.empty()) bead.write_csv(opt.bead_csv);
  if (!opt.bead_plot.empty() && !bead.write_plot(opt.bead_plot)) {
    std::fprintf(stderr, "sealsim: --bead-plot %s: no job ran, so there is no bead to plot\n",
                 opt.bead_plot.c_str());
  }
  if (g_stop_signal != 0 && opt.exit_after_job && !finished) exit_code = 3;

  const double wall_s = std::chrono::duration<double>(Clock::now() - wall_start).count();
  console.keep(STDOUT_FILENO,
               stats.text({*machine, contour, link, schedule, opt.on_chip(), opt.speed,
                           wall_s, trace.dropped_rows(), motion.dropped_rows(), table.frame,
                           table.power_up, table.power_up_faults}) +
                   bead.stats_text());
  console.close();  // the one wait for the reader of stdout: the simulation is over
  return exit_code;
}

void add_fault_options(CLI::App& app, const std::string& side, const std::string& what,
                       sim::FaultRates& rates) {
  app.add_option("--" + side + "-corrupt", rates.corrupt, "Probability per byte " + what + " of a flipped bit")
      ->check(CLI::Range(0.0, 1.0));
  app.add_option("--" + side + "-drop", rates.drop, "Probability per byte " + what + " of a drop")
      ->check(CLI::Range(0.0, 1.0));
  app.add_option("--" + side + "-duplicate", rates.duplicate,
                 "Probability per byte " + what + " of a duplicate")
      ->check(CLI::Range(0.0, 1.0));
  app.add_option("--" + side + "-garbage-rate", rates.garbage_per_s,
                 "Random garbage bursts per wall-clock second " + what +
                     " (the same in wall time at any --speed)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--" + side + "-garbage-bytes", rates.garbage_bytes, "Bytes per garbage burst " + what)
      ->check(CLI::Range(1u, 4096u));
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"sealsim: the autoseal controller on a simulated robot, served on a pseudo-tty.\n"
               "The controller is the firmware core compiled for the host, or with --firmware the\n"
               "real sealfw.elf running in simavr (ATmega2560 at 16 MHz) on the same plant."};
  Options opt;
  app.add_option("--link", opt.link, "Keep a symlink to the pty's slave at PATH (removed on exit)");
  app.add_option("--baud", opt.baud, "Emulated UART rate, 8N1 (0: no limit)")->capture_default_str();
  app.add_option("--trace", opt.trace,
                 "CSV of every executed code: index,code,target_x_steps,target_y_steps,x_mm,y_mm,"
                 "t_s,session (targets in steps from machine zero, the carriage in machine mm)");
  app.add_option("--motion-trace", opt.motion_trace,
                 "CSV of the carriage every 10 ms of simulated time (--motion-period-ms): t_s,x_mm,"
                 "y_mm,state,valve,nozzle_down (machine mm; homing, jogs, travel moves, jobs and idle alike)");
  app.add_option("--motion-period-ms", opt.motion_period_ms, "The motion trace's sampling period, ms of simulated time")
      ->check(CLI::Range(sim::MotionTrace::kMinPeriodMs, sim::MotionTrace::kMaxPeriodMs));
  app.add_option("--plot", opt.plots,
                 "The table (travel, stops, switches), the travel moves (dashed) and the bead path "
                 "(planned vs executed), machine mm, .png and/or .svg (repeatable)");
  app.add_option("--bead", opt.bead_csv,
                 "CSV of the last job's bead: s_mm,volume_mm3_per_mm,ratio,x_mm,y_mm, one row per 0.5 mm "
                 "of the carriage's path (the dispenser.* plant parameters model the material)");
  app.add_option("--bead-plot", opt.bead_plot,
                 "PNG of the last job's bead: the path coloured by volume per mm over nominal, gaps and "
                 "blobs ringed, the figures in the title");
  app.add_option("--power-up", opt.power_up,
                 "X,Y: where the carriage is at power-up, table mm (= machine mm with the default "
                 "switch layout), inside the hard stops (default: the config's x.start_mm / "
                 "y.start_mm, else the middle of the travel: 250,200 for 500 x 400 mm)");
  app.add_option("--travel", opt.travel,
                 "X,Y: the table's travel in whole mm, 10 .. 2000, for the plant and the "
                 "controller's travel_x_mm / travel_y_mm alike (default 500,400)");
  app.add_option("--switch-fault", opt.switch_faults,
                 "SWITCH=KIND[@S]: SWITCH X-min, X-max, Y-min or Y-max; KIND never (never triggers), "
                 "stuck (stuck pressed), broken (broken wire, reads pressed) or none; from power-up, "
                 "or from S seconds of simulated time (host core only) (repeatable)");
  app.add_option("--config", opt.config,
                 "key = value file of plant and controller parameters (with --firmware: plant "
                 "keys only, controller.* keys are refused). The plant's limits (travel, hard "
                 "stops, four switches) are on unless it says limits = 0; x.travel_mm and "
                 "controller.travel_x_mm (and the y pair) are one value: set either")
      ->check(CLI::ExistingFile);
  app.add_option("--firmware", opt.firmware,
                 "Run this sealfw.elf in simavr as the controller (hardware in the loop); with "
                 "--bootloader: the image already in flash");
  app.add_option("--bootloader", opt.bootloader,
                 "A Mega 2560 with this bootloader (.hex) in its boot section, started at every "
                 "reset (BOOTRST), so avrdude can flash it over the pty (e.g. Debian's "
                 "arduino-core-avr: /usr/share/arduino/hardware/arduino/avr/bootloaders/stk500v2/"
                 "stk500boot_v2_mega2560.hex). Without --firmware the application section is "
                 "erased, as a new board's. An STK500v2 sign-on after 250 ms of quiet line resets "
                 "the chip first, as avrdude's DTR pulse does");
  app.add_option("--image", opt.images,
                 "With --bootloader: a sealfw.elf that may be flashed; when the flash holds its "
                 "program, sealsim reads its probe (codes executed, cycle figures) (repeatable)");
  app.add_option("--eeprom", opt.eeprom,
                 "File of the controller's EEPROM (its saved settings), read at start, written "
                 "when a save completes and at exit; with --firmware the chip's own EEPROM "
                 "(default: $XDG_STATE_HOME/autoseal/sealsim.eeprom, else "
                 "~/.local/state/autoseal/sealsim.eeprom; `none`: no file)");
  app.add_option("--speed", opt.speed, "Simulated time runs K times faster than real time")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_flag("--exit-after-job", opt.exit_after_job,
               "Exit 0 when a job completes, 1 on a fault, once the host has closed the port (at "
               "most 5 s later), so its last replies reach it");
  app.add_flag("--no-reset-on-open", opt.no_reset_on_open,
               "The board does not reset when the host opens the port (by default it does, as a "
               "Mega's DTR auto-reset: unless the last one to close the port left HUPCL cleared, "
               "as sealsend does; the first open after sealsim starts finds it just booted)");
  app.add_option("--seed", opt.seed, "Seed for session ids and fault injection (0: random)");
  add_fault_options(app, "rx", "to the controller", opt.rx);
  add_fault_options(app, "tx", "to the host", opt.tx);
  app.add_option("--reset-at-index", opt.plan.reset_at_index,
                 "Reset the controller once, right after code N-1 completes (code N is next)");
  app.add_option("--hang-at-index", opt.plan.hang_at_index,
                 "With --firmware: hang the image's main loop once, right after code N-1 completes; "
                 "only the AVR watchdog brings it back (a reset with a new session)");
  app.add_option("--estop-at-index", opt.plan.estop_at_index,
                 "Press the e-stop (input low) right after code N-1 completes; it stays pressed");
  app.add_option("--estop-at", opt.plan.estop_at_s,
                 "Press the e-stop at S seconds of simulated time; it stays pressed")
      ->check(CLI::NonNegativeNumber);
  app.footer(
      std::string(
          "Stats: following error is the controller's reference minus its encoders (host core only;\n"
          "n/a with --firmware, it lives inside the image); contour error is the carriage (plant)\n"
          "against the planned lattice path, the same figure for both. With --firmware the link\n"
          "counters are those of the last STATUS the image sent, and its link watchdog (500 ms) runs\n"
          "in simulated time, not scaled by --speed: 500/K ms of wall time. A sender with 100 ms\n"
          "heartbeats survives a lost one while --speed stays at or below 2.5.\n\n") +
      sim::controller_params_help());
  CLI11_PARSE(app, argc, argv);
  if (opt.on_chip() && opt.speed > 2.5) {
    std::fprintf(stderr,
                 "sealsim: warning: --speed %.1f with --firmware: the image's 500 ms link watchdog "
                 "is in simulated time (%.0f ms of wall time); a sender's 100 ms heartbeats may "
                 "not keep it fed\n",
                 opt.speed, 500.0 / opt.speed);
  }
  try {
    return run(opt);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "sealsim: %s\n", e.what());
    return 2;
  }
}
