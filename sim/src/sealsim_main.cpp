// sealsim: the firmware core on the host, driving the plant model, served on a pseudo-tty so the
// real sender talks to it unchanged. First stdout line: the pty's slave path.
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <termios.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iostream>
#include <memory>
#include <optional>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "autoseal/sim/fault_injector.h"
#include "autoseal/sim/machine.h"
#include "autoseal/sim/path_plot.h"
#include "autoseal/sim/sim_config.h"
#ifdef AUTOSEAL_HAVE_SIMAVR
#include "autoseal/sim/firmware_machine.h"
#endif

namespace {

using namespace autoseal;
using Clock = std::chrono::steady_clock;

volatile std::sig_atomic_t g_stop_signal = 0;
void on_signal(int sig) { g_stop_signal = sig; }

struct Options {
  std::string link;
  uint32_t baud = 115200;
  std::string trace;
  std::vector<std::string> plots;
  std::string config;
  std::string firmware;  // sealfw.elf: run the image in simavr instead of the host core
  double speed = 1.0;
  bool exit_after_job = false;
  uint64_t seed = 0;
  sim::FaultRates rx;  // host -> controller
  sim::FaultRates tx;  // controller -> host
  std::optional<uint32_t> reset_at_index;
  std::optional<uint32_t> hang_at_index;
  std::optional<uint32_t> estop_at_index;
  std::optional<double> estop_at_s;
};

// The pseudo-tty, raw mode, master non-blocking. The slave stays open here too, so the master
// never reads EIO while no client has it open (the sender may close and reopen the port).
class Pty {
 public:
  Pty() {
    master_ = posix_openpt(O_RDWR | O_NOCTTY);
    if (master_ < 0 || grantpt(master_) != 0 || unlockpt(master_) != 0) {
      throw std::runtime_error(std::string("cannot open a pseudo-tty: ") + std::strerror(errno));
    }
    const char* name = ptsname(master_);
    if (name == nullptr) throw std::runtime_error("ptsname failed");
    slave_path_ = name;
    slave_ = open(name, O_RDWR | O_NOCTTY);
    if (slave_ < 0) throw std::runtime_error("cannot open " + slave_path_);
    termios t{};
    tcgetattr(slave_, &t);
    cfmakeraw(&t);
    tcsetattr(slave_, TCSANOW, &t);
    fcntl(master_, F_SETFL, fcntl(master_, F_GETFL) | O_NONBLOCK);
  }
  ~Pty() {
    if (slave_ >= 0) close(slave_);
    if (master_ >= 0) close(master_);
  }
  Pty(const Pty&) = delete;
  Pty& operator=(const Pty&) = delete;
  int fd() const { return master_; }
  const std::string& slave_path() const { return slave_path_; }
  // Lets go of sealsim's own slave descriptor, so that host_closed() can tell when the host has
  // closed the port too.
  void release_slave() {
    if (slave_ >= 0) close(slave_);
    slave_ = -1;
  }
  // After release_slave(): no one has the slave open any more (the master sees a hang-up).
  bool host_closed() const {
    if (slave_ >= 0) return false;
    pollfd p{master_, POLLIN, 0};
    return poll(&p, 1, 0) > 0 && (p.revents & POLLHUP) != 0;
  }

 private:
  int master_ = -1;
  int slave_ = -1;
  std::string slave_path_;
};

struct Stats {
  uint64_t codes = 0;
  uint32_t jobs_completed = 0;
  double last_cycle_s = 0;
  double total_cycle_s = 0;
  double max_error_mm = 0;
  double sum_error2 = 0;
  uint64_t error_samples = 0;
  uint32_t underruns_before = 0;  // summed over earlier sessions
  uint32_t underruns = 0;         // this session
  uint32_t faults = 0;
  std::vector<std::string> fault_names;
  uint32_t resets = 0;
  uint32_t hangs = 0;
  std::optional<double> estop_at_s;
};

double segment_distance(sim::PlotPoint p, sim::PlotPoint a, sim::PlotPoint b) {
  const double dx = b.x_mm - a.x_mm, dy = b.y_mm - a.y_mm;
  const double len2 = dx * dx + dy * dy;
  double t = len2 > 0 ? ((p.x_mm - a.x_mm) * dx + (p.y_mm - a.y_mm) * dy) / len2 : 0.0;
  t = std::clamp(t, 0.0, 1.0);
  return std::hypot(p.x_mm - (a.x_mm + t * dx), p.y_mm - (a.y_mm + t * dy));
}

// Contour error: distance from the carriage (the plant, sampled every millisecond of a job) to
// the planned lattice path. Needs nothing from inside the controller, so it is the same figure
// for the host core and for the image. A sample taken while code k runs is measured against the
// segments into and out of the target of code k-1.
class ContourTracker {
 public:
  void start(sim::PlotPoint origin_mm) {
    origin_ = origin_mm;
    a_ = b_ = {0, 0};
    pending_.clear();
    active_ = true;
  }
  void stop() {
    flush(b_);
    active_ = false;
  }
  bool active() const { return active_; }
  sim::PlotPoint relative(sim::PlotPoint absolute_mm) const {
    return {absolute_mm.x_mm - origin_.x_mm, absolute_mm.y_mm - origin_.y_mm};
  }
  void sample(sim::PlotPoint absolute_mm) {
    if (active_) pending_.push_back(relative(absolute_mm));
  }
  void code_done(sim::PlotPoint target_mm) {
    if (!active_) return;
    flush(target_mm);
    a_ = b_;
    b_ = target_mm;
  }
  double max_mm = 0;
  double sum2 = 0;
  uint64_t samples = 0;

 private:
  void flush(sim::PlotPoint c) {
    for (const sim::PlotPoint& p : pending_) {
      const double e = std::min(segment_distance(p, a_, b_), segment_distance(p, b_, c));
      max_mm = std::max(max_mm, e);
      sum2 += e * e;
      ++samples;
    }
    pending_.clear();
  }
  sim::PlotPoint origin_{0, 0}, a_{0, 0}, b_{0, 0};
  std::vector<sim::PlotPoint> pending_;
  bool active_ = false;
};

bool in_job(ControllerState state) {
  return state == ControllerState::kRunning || state == ControllerState::kStopping ||
         state == ControllerState::kHold;
}

int run(const Options& opt) {
  struct sigaction sa{};
  sa.sa_handler = on_signal;
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);

  sim::SimConfig config;
  std::vector<std::string> controller_keys;
  if (!opt.config.empty()) sim::load_sim_config(opt.config, config, &controller_keys);
  const uint64_t seed = opt.seed != 0 ? opt.seed : std::random_device{}();
  std::unique_ptr<sim::Machine> machine;
  if (!opt.firmware.empty()) {
#ifdef AUTOSEAL_HAVE_SIMAVR
    if (!controller_keys.empty()) {
      std::string list;
      for (const std::string& k : controller_keys) list += "\n  " + k;
      throw std::runtime_error(
          "--firmware: controller parameters are compiled into the image and cannot be set from "
          "--config (only plant keys can); remove these lines or rebuild the image:" + list);
    }
    machine = sim::make_firmware_machine(opt.firmware, config.plant, opt.baud);
#else
    throw std::runtime_error("--firmware: this sealsim was built without simavr/libelf");
#endif
  } else {
    if (opt.hang_at_index) {
      throw std::runtime_error("--hang-at-index needs --firmware: the host core has no watchdog");
    }
    // The link watchdog faces the outside world: scaled by --speed so it stays 500 ms (or as
    // configured) of wall-clock time for a sender that paces its heartbeats in real time.
    const double scaled = config.controller.link_timeout_ms * opt.speed;
    config.controller.link_timeout_ms = static_cast<uint16_t>(std::min(65535.0, std::round(scaled)));
    machine = sim::make_host_machine(config.plant, config.controller, opt.baud, seed);
  }
  sim::FaultInjector rx_faults(opt.rx, seed ^ 0x5eed0001u);
  sim::FaultInjector tx_faults(opt.tx, seed ^ 0x5eed0002u);

  Pty pty;
  // The link exists before the path is announced, so a reader of the first line can use either.
  if (!opt.link.empty()) {
    std::remove(opt.link.c_str());
    if (symlink(pty.slave_path().c_str(), opt.link.c_str()) != 0) {
      throw std::runtime_error("cannot create link " + opt.link + ": " + std::strerror(errno));
    }
  }
  std::cout << pty.slave_path() << std::endl;

  std::ofstream trace;
  if (!opt.trace.empty()) {
    trace.open(opt.trace);
    if (!trace) throw std::runtime_error("cannot write trace " + opt.trace);
    trace << "index,code,target_x_steps,target_y_steps,x_mm,y_mm,t_s,session\n";
  }
  // With --firmware these are the image's compiled-in defaults, the same ControllerConfig.
  const double counts_per_mm =
      config.controller.counts_per_rev / (config.controller.lead_um / 1000.0);
  const double step_mm = config.controller.step_um / 1000.0;
  const auto carriage_mm = [&] {
    const sim::Plant& p = machine->plant();
    return sim::PlotPoint{p.encoder_count(sim::Axis::kX) / counts_per_mm,
                          p.encoder_count(sim::Axis::kY) / counts_per_mm};
  };

  Stats stats;
  sim::PathPlot plot;
  ContourTracker contour;
  bool reset_due = false, reset_injected = false;  // --reset-at-index fires once
  bool hang_due = false, hang_injected = false;    // --hang-at-index fires once
  bool estop_pressed = false;
  machine->set_code_done([&](const core::CodeDone& done) {
    ++stats.codes;
    if (trace.is_open()) {
      char row[160];
      std::snprintf(row, sizeof row, "%u,%u,%d,%d,%.4f,%.4f,%.3f,%08x\n", done.index,
                    to_value(done.code), done.target.x, done.target.y, done.measured_x / counts_per_mm,
                    done.measured_y / counts_per_mm, machine->time_s(), machine->view().session_id);
      trace << row;
    }
    const sim::PlotPoint target{done.target.x * step_mm, done.target.y * step_mm};
    if (!plot.planned.empty()) plot.planned.back().push_back(target);
    contour.code_done(target);
    const uint32_t next = done.index + 1;
    if (opt.reset_at_index && !reset_injected && next == *opt.reset_at_index) {
      reset_due = reset_injected = true;
    }
    if (opt.hang_at_index && !hang_injected && next == *opt.hang_at_index) {
      hang_due = hang_injected = true;
    }
    if (opt.estop_at_index && !estop_pressed && next == *opt.estop_at_index) {
      machine->set_estop(true);
      estop_pressed = true;
      stats.estop_at_s = machine->time_s();
    }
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
      pty.release_slave();
    }
  };
  ControllerState previous = machine->view().state;
  uint32_t session = machine->view().session_id;
  bool fault_name_pending = false;
  uint64_t job_start_ms = 0;
  std::vector<uint8_t> inbound, pending_out;
  const auto wall_start = Clock::now();
  auto pace_origin = wall_start;  // wall time of simulated time 0, as paced
  constexpr auto kMaxPaceLag = std::chrono::milliseconds(20);
  auto last_tick = wall_start;
  uint8_t buffer[4096];

  while (!finished && g_stop_signal == 0) {
    const auto now = Clock::now();
    const double wall_dt = std::chrono::duration<double>(now - last_tick).count();
    last_tick = now;
    for (;;) {
      const ssize_t n = read(pty.fd(), buffer, sizeof buffer);
      if (n <= 0) break;
      rx_faults.process(buffer, static_cast<size_t>(n), inbound);
    }
    if (!finishing_since) rx_faults.tick(wall_dt, inbound);
    machine->host_write(inbound.data(), inbound.size());
    inbound.clear();

    machine->step();

    const std::vector<uint8_t> bytes = machine->host_read();
    tx_faults.process(bytes.data(), bytes.size(), pending_out);
    if (!finishing_since) tx_faults.tick(wall_dt, pending_out);
    while (!pending_out.empty()) {
      const ssize_t n = write(pty.fd(), pending_out.data(), pending_out.size());
      if (n <= 0) break;
      pending_out.erase(pending_out.begin(), pending_out.begin() + n);
    }
    if (pending_out.size() > (1u << 16)) pending_out.clear();  // nobody reads: the line overruns

    if (opt.estop_at_s && !estop_pressed && machine->time_s() >= *opt.estop_at_s) {
      machine->set_estop(true);
      estop_pressed = true;
      stats.estop_at_s = machine->time_s();
    }

    const sim::ControllerView v = machine->view();
    if (v.session_id != session) {
      stats.underruns_before += stats.underruns;
      stats.underruns = 0;
      session = v.session_id;
    }
    if (in_job(v.state)) stats.underruns = v.underruns;
    if (fault_name_pending && v.fault != FaultCode::kNone) {
      stats.fault_names.push_back(fault_description(v.fault, v.internal_fault));
      fault_name_pending = false;
    }
    if (in_job(v.state) && contour.active()) {
      const sim::PlotPoint at = carriage_mm();
      contour.sample(at);
      if (v.following_error_x_counts) {
        const double e = std::hypot(*v.following_error_x_counts, *v.following_error_y_counts) /
                         counts_per_mm;
        stats.max_error_mm = std::max(stats.max_error_mm, e);
        stats.sum_error2 += e * e;
        ++stats.error_samples;
      }
      if (machine->elapsed_ms() % 5 == 0 && !plot.executed.empty()) {
        plot.executed.back().push_back(contour.relative(at));
      }
    }
    if (v.state != previous) {
      if (previous == ControllerState::kIdle && v.state == ControllerState::kRunning) {
        job_start_ms = machine->elapsed_ms();
        plot.planned.push_back({{0, 0}});
        plot.executed.push_back({{0, 0}});
        contour.start(carriage_mm());
      }
      if (!in_job(v.state)) contour.stop();
      if (v.state == ControllerState::kFault) {
        ++stats.faults;
        fault_name_pending = v.fault == FaultCode::kNone;
        if (!fault_name_pending) {
          stats.fault_names.push_back(fault_description(v.fault, v.internal_fault));
        }
        if (opt.exit_after_job) {
          exit_code = 1;
          finish();
        }
      }
      if (v.state == ControllerState::kIdle && previous != ControllerState::kFault &&
          v.done_index == v.end_index && v.end_index != 0) {
        ++stats.jobs_completed;
        stats.last_cycle_s = static_cast<double>(machine->elapsed_ms() - job_start_ms) / 1000.0;
        stats.total_cycle_s += stats.last_cycle_s;
        if (opt.exit_after_job) finish();
      }
      previous = v.state;
    }
    if (finishing_since) {
      if (pty.host_closed() || now - *finishing_since >= std::chrono::seconds(5)) finished = true;
    }
    if (reset_due || hang_due) {
      if (reset_due) {
        ++stats.resets;
        machine->reset();
      } else {
        ++stats.hangs;
        machine->hang_main_loop();
      }
      reset_due = hang_due = false;
      contour.stop();
      previous = machine->view().state;
    }

    // Pace simulated time at --speed times the wall clock. A simulation that fell behind (simavr
    // short of --speed, or the process descheduled) does not race to catch up: that would run
    // faster than --speed and shrink every timeout the sender sees in wall time.
    const auto due = pace_origin + std::chrono::duration_cast<Clock::duration>(
                                       std::chrono::duration<double, std::milli>(
                                           static_cast<double>(machine->elapsed_ms()) / opt.speed));
    const auto after = Clock::now();
    if (after - due > kMaxPaceLag) pace_origin += (after - due) - kMaxPaceLag;
    if (due > after) {
      const auto wait = std::chrono::duration_cast<std::chrono::nanoseconds>(due - after);
      timespec ts{static_cast<time_t>(wait.count() / 1'000'000'000),
                  static_cast<long>(wait.count() % 1'000'000'000)};
      pollfd pfd{pty.fd(), 0, 0};
      ppoll(&pfd, 1, &ts, nullptr);
    }
  }
  if (fault_name_pending) stats.fault_names.push_back("unknown");

  if (!opt.link.empty()) unlink(opt.link.c_str());
  if (trace.is_open()) trace.close();
  for (const std::string& path : opt.plots) sim::write_plot(plot, path);
  if (g_stop_signal != 0 && opt.exit_after_job && !finished) exit_code = 3;

  const double wall_s = std::chrono::duration<double>(Clock::now() - wall_start).count();
  const bool firmware = !opt.firmware.empty();
  const sim::ControllerView v = machine->view();
  const LinkCounters& link = v.link;
  const auto rms = [](double sum2, uint64_t n) {
    return n ? std::sqrt(sum2 / static_cast<double>(n)) : 0.0;
  };
  std::printf("sealsim stats\n");
  std::printf("  controller:          %s\n", machine->description().c_str());
  std::printf("  codes executed:      %llu\n", static_cast<unsigned long long>(stats.codes));
  std::printf("  jobs completed:      %u\n", stats.jobs_completed);
  std::printf("  cycle time:          %.3f s (last job), %.3f s (all jobs)\n", stats.last_cycle_s,
              stats.total_cycle_s);
  if (firmware) {
    std::printf("  following error:     n/a (inside the image; see contour error)\n");
  } else {
    std::printf("  following error:     max %.4f mm, rms %.4f mm (controller reference vs encoders)\n",
                stats.max_error_mm, rms(stats.sum_error2, stats.error_samples));
  }
  std::printf("  contour error:       max %.4f mm, rms %.4f mm (carriage vs planned lattice path)\n",
              contour.max_mm, rms(contour.sum2, contour.samples));
  std::printf("  underruns:           %u\n", stats.underruns_before + stats.underruns);
  std::printf("  faults:              %u", stats.faults);
  for (const std::string& name : stats.fault_names) std::printf(" [%s]", name.c_str());
  std::printf("\n  resets injected:     %u\n", stats.resets);
  std::printf("  hangs injected:      %u\n", stats.hangs);
  if (stats.estop_at_s) {
    std::printf("  e-stop pressed:      at %.3f s\n", *stats.estop_at_s);
  } else {
    std::printf("  e-stop pressed:      never\n");
  }
  std::printf("  link (%s): frames ok %u, crc errors %u, framing errors %u, "
              "duplicates %u, naks %u, uart overruns %u, uart frame errors %u\n",
              firmware ? "last STATUS" : "this session", link.frames_ok, link.crc_errors,
              link.framing_errors, link.duplicates, link.naks_sent, link.uart_overruns,
              link.uart_frame_errors);
  const auto& ri = rx_faults.counts();
  const auto& ti = tx_faults.counts();
  std::printf("  injected to controller: corrupted %llu, dropped %llu, duplicated %llu, bursts %llu\n",
              static_cast<unsigned long long>(ri.corrupted), static_cast<unsigned long long>(ri.dropped),
              static_cast<unsigned long long>(ri.duplicated), static_cast<unsigned long long>(ri.bursts));
  std::printf("  injected to host:       corrupted %llu, dropped %llu, duplicated %llu, bursts %llu\n",
              static_cast<unsigned long long>(ti.corrupted), static_cast<unsigned long long>(ti.dropped),
              static_cast<unsigned long long>(ti.duplicated), static_cast<unsigned long long>(ti.bursts));
  std::printf("  drive at exit:       x %d, y %d (0: motor off)\n", machine->drive_x(),
              machine->drive_y());
  for (const std::string& line : machine->extra_stats()) std::printf("  %s\n", line.c_str());
  std::printf("  simulated time:      %.3f s in %.3f s wall (speed %.1f, reached %.1f)\n",
              machine->time_s(), wall_s, opt.speed, wall_s > 0 ? machine->time_s() / wall_s : 0.0);
  std::fflush(stdout);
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
  app.add_option("--trace", opt.trace, "CSV of every executed code");
  app.add_option("--plot", opt.plots, "Planned vs executed path, .png and/or .svg (repeatable)");
  app.add_option("--config", opt.config,
                 "key = value file of plant and controller parameters (with --firmware: plant "
                 "keys only, controller.* keys are refused)")
      ->check(CLI::ExistingFile);
  app.add_option("--firmware", opt.firmware,
                 "Run this sealfw.elf in simavr as the controller (hardware in the loop)");
  app.add_option("--speed", opt.speed, "Simulated time runs K times faster than real time")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_flag("--exit-after-job", opt.exit_after_job,
               "Exit 0 when a job completes, 1 on a fault, once the host has closed the port (at "
               "most 5 s later), so its last replies reach it");
  app.add_option("--seed", opt.seed, "Seed for session ids and fault injection (0: random)");
  add_fault_options(app, "rx", "to the controller", opt.rx);
  add_fault_options(app, "tx", "to the host", opt.tx);
  app.add_option("--reset-at-index", opt.reset_at_index,
                 "Reset the controller once, right after code N-1 completes (code N is next)");
  app.add_option("--hang-at-index", opt.hang_at_index,
                 "With --firmware: hang the image's main loop once, right after code N-1 completes; "
                 "only the AVR watchdog brings it back (a reset with a new session)");
  app.add_option("--estop-at-index", opt.estop_at_index,
                 "Press the e-stop (input low) right after code N-1 completes; it stays pressed");
  app.add_option("--estop-at", opt.estop_at_s,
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
  if (!opt.firmware.empty() && opt.speed > 2.5) {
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
