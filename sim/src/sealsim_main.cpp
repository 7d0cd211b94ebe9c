// sealsim: the firmware core on the host, driving the plant model, served on a pseudo-tty so the
// real sender talks to it unchanged. First stdout line: the pty's slave path.
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iostream>
#include <optional>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "autoseal/sim/fault_injector.h"
#include "autoseal/sim/path_plot.h"
#include "autoseal/sim/sim_config.h"
#include "autoseal/sim/sim_machine.h"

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
  double speed = 1.0;
  bool exit_after_job = false;
  uint64_t seed = 0;
  sim::FaultRates rx;  // host -> controller
  sim::FaultRates tx;  // controller -> host
  std::optional<uint32_t> reset_at_index;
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
  uint32_t underruns = 0;
  uint32_t faults = 0;
  std::vector<std::string> fault_names;
  uint32_t resets = 0;
};

int run(const Options& opt) {
  struct sigaction sa{};
  sa.sa_handler = on_signal;
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);

  sim::SimConfig config;
  if (!opt.config.empty()) sim::load_sim_config(opt.config, config);
  // The link watchdog faces the outside world: scaled by --speed so it stays 500 ms (or as
  // configured) of wall-clock time for a sender that paces its heartbeats in real time.
  const double scaled = config.controller.link_timeout_ms * opt.speed;
  config.controller.link_timeout_ms = static_cast<uint16_t>(std::min(65535.0, std::round(scaled)));

  const uint64_t seed = opt.seed != 0 ? opt.seed : std::random_device{}();
  sim::SimMachine machine(config.plant, config.controller, opt.baud, seed);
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
  const double counts_per_mm =
      config.controller.counts_per_rev / (config.controller.lead_um / 1000.0);
  const double step_mm = config.controller.step_um / 1000.0;

  Stats stats;
  sim::PathPlot plot;
  bool reset_due = false;
  bool reset_injected = false;  // --reset-at-index fires once
  machine.set_code_done([&](const core::CodeDone& done) {
    ++stats.codes;
    if (trace.is_open()) {
      char row[160];
      std::snprintf(row, sizeof row, "%u,%u,%d,%d,%.4f,%.4f,%.3f,%08x\n", done.index,
                    to_value(done.code), done.target.x, done.target.y, done.measured_x / counts_per_mm,
                    done.measured_y / counts_per_mm, machine.time_s(),
                    machine.controller().session_id());
      trace << row;
    }
    if (!plot.planned.empty()) {
      plot.planned.back().push_back({done.target.x * step_mm, done.target.y * step_mm});
    }
    if (opt.reset_at_index && !reset_injected && done.index + 1 == *opt.reset_at_index) {
      reset_due = true;
      reset_injected = true;
    }
  });

  int exit_code = 0;
  bool finished = false;
  // After the job ends (--exit-after-job), keep serving 200 ms of wall time so the last
  // ACK/STATUS leaves the emulated UART and reaches the host before the pty closes.
  std::optional<uint64_t> linger_until_ms;
  const auto linger = [&] {
    if (!linger_until_ms) {
      linger_until_ms = machine.elapsed_ms() + static_cast<uint64_t>(std::ceil(200.0 * opt.speed));
    }
  };
  ControllerState previous = machine.controller().state();
  uint64_t job_start_ms = 0;
  std::vector<uint8_t> inbound, outbound, pending_out;
  const auto wall_start = Clock::now();
  uint8_t buffer[4096];

  while (!finished && g_stop_signal == 0) {
    for (;;) {
      const ssize_t n = read(pty.fd(), buffer, sizeof buffer);
      if (n <= 0) break;
      rx_faults.process(buffer, static_cast<size_t>(n), inbound);
    }
    rx_faults.tick_ms(inbound);
    machine.host_write(inbound);
    inbound.clear();

    machine.step();

    const std::vector<uint8_t> bytes = machine.host_read();
    tx_faults.process(bytes.data(), bytes.size(), pending_out);
    tx_faults.tick_ms(pending_out);
    while (!pending_out.empty()) {
      const ssize_t n = write(pty.fd(), pending_out.data(), pending_out.size());
      if (n <= 0) break;
      pending_out.erase(pending_out.begin(), pending_out.begin() + n);
    }
    if (pending_out.size() > (1u << 16)) pending_out.clear();  // nobody reads: the line overruns

    const core::Controller& c = machine.controller();
    const ControllerState state = c.state();
    if (state == ControllerState::kRunning || state == ControllerState::kStopping ||
        state == ControllerState::kHold) {
      const double ex = c.following_error_x_q8() / 256.0 / counts_per_mm;
      const double ey = c.following_error_y_q8() / 256.0 / counts_per_mm;
      const double e = std::hypot(ex, ey);
      stats.max_error_mm = std::max(stats.max_error_mm, e);
      stats.sum_error2 += e * e;
      ++stats.error_samples;
      if (machine.elapsed_ms() % 5 == 0 && !plot.executed.empty()) {
        plot.executed.back().push_back({c.measured_x() / counts_per_mm, c.measured_y() / counts_per_mm});
      }
    }
    if (state != previous) {
      if (previous == ControllerState::kIdle && state == ControllerState::kRunning) {
        job_start_ms = machine.elapsed_ms();
        plot.planned.push_back({{0, 0}});
        plot.executed.push_back({{0, 0}});
      }
      if (previous != ControllerState::kIdle && previous != ControllerState::kFault) {
        stats.underruns = c.underruns();
      }
      if (state == ControllerState::kFault) {
        ++stats.faults;
        stats.fault_names.push_back(fault_code_name(c.fault()));
        if (opt.exit_after_job) {
          exit_code = 1;
          linger();
        }
      }
      if (state == ControllerState::kIdle && previous != ControllerState::kFault &&
          c.queue().done_index() == c.end_index() && c.end_index() != 0) {
        ++stats.jobs_completed;
        stats.last_cycle_s = static_cast<double>(machine.elapsed_ms() - job_start_ms) / 1000.0;
        stats.total_cycle_s += stats.last_cycle_s;
        if (opt.exit_after_job) linger();
      }
      previous = state;
    }
    if (linger_until_ms && machine.elapsed_ms() >= *linger_until_ms && pending_out.empty()) {
      finished = true;
    }
    if (reset_due) {
      reset_due = false;
      ++stats.resets;
      stats.underruns = c.underruns();
      machine.reset(ResetCause::kSimulated);
      previous = machine.controller().state();
    }

    // Pace simulated time at --speed times the wall clock.
    const auto due = wall_start + std::chrono::duration_cast<Clock::duration>(
                                      std::chrono::duration<double, std::milli>(
                                          static_cast<double>(machine.elapsed_ms()) / opt.speed));
    const auto now = Clock::now();
    if (due > now) {
      const auto wait = std::chrono::duration_cast<std::chrono::nanoseconds>(due - now);
      timespec ts{static_cast<time_t>(wait.count() / 1'000'000'000),
                  static_cast<long>(wait.count() % 1'000'000'000)};
      pollfd pfd{pty.fd(), 0, 0};
      ppoll(&pfd, 1, &ts, nullptr);
    }
  }

  if (!opt.link.empty()) unlink(opt.link.c_str());
  if (trace.is_open()) trace.close();
  for (const std::string& path : opt.plots) sim::write_plot(plot, path);
  if (g_stop_signal != 0 && opt.exit_after_job && !finished) exit_code = 3;

  const double wall_s = std::chrono::duration<double>(Clock::now() - wall_start).count();
  const LinkCounters& link = machine.controller().link();
  const double rms = stats.error_samples
                         ? std::sqrt(stats.sum_error2 / static_cast<double>(stats.error_samples))
                         : 0.0;
  std::printf("sealsim stats\n");
  std::printf("  codes executed:      %llu\n", static_cast<unsigned long long>(stats.codes));
  std::printf("  jobs completed:      %u\n", stats.jobs_completed);
  std::printf("  cycle time:          %.3f s (last job), %.3f s (all jobs)\n", stats.last_cycle_s,
              stats.total_cycle_s);
  std::printf("  following error:     max %.4f mm, rms %.4f mm\n", stats.max_error_mm, rms);
  std::printf("  underruns:           %u\n", stats.underruns);
  std::printf("  faults:              %u", stats.faults);
  for (const std::string& name : stats.fault_names) std::printf(" [%s]", name.c_str());
  std::printf("\n  resets injected:     %u\n", stats.resets);
  std::printf("  link (this session): frames ok %u, crc errors %u, framing errors %u, "
              "duplicates %u, naks %u, rx overruns %u\n",
              link.frames_ok, link.crc_errors, link.framing_errors, link.duplicates, link.naks_sent,
              machine.rx_overruns());
  const auto& ri = rx_faults.counts();
  const auto& ti = tx_faults.counts();
  std::printf("  injected to controller: corrupted %llu, dropped %llu, duplicated %llu, bursts %llu\n",
              static_cast<unsigned long long>(ri.corrupted), static_cast<unsigned long long>(ri.dropped),
              static_cast<unsigned long long>(ri.duplicated), static_cast<unsigned long long>(ri.bursts));
  std::printf("  injected to host:       corrupted %llu, dropped %llu, duplicated %llu, bursts %llu\n",
              static_cast<unsigned long long>(ti.corrupted), static_cast<unsigned long long>(ti.dropped),
              static_cast<unsigned long long>(ti.duplicated), static_cast<unsigned long long>(ti.bursts));
  std::printf("  simulated time:      %.3f s in %.3f s wall (speed %.1f)\n", machine.time_s(), wall_s,
              opt.speed);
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
                 "Random garbage bursts per simulated second " + what)
      ->check(CLI::NonNegativeNumber);
  app.add_option("--" + side + "-garbage-bytes", rates.garbage_bytes, "Bytes per garbage burst " + what)
      ->check(CLI::Range(1u, 4096u));
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"sealsim: the autoseal controller core on a simulated robot, served on a pseudo-tty"};
  Options opt;
  app.add_option("--link", opt.link, "Keep a symlink to the pty's slave at PATH (removed on exit)");
  app.add_option("--baud", opt.baud, "Emulated UART rate, 8N1 (0: no limit)")->capture_default_str();
  app.add_option("--trace", opt.trace, "CSV of every executed code");
  app.add_option("--plot", opt.plots, "Planned vs executed path, .png and/or .svg (repeatable)");
  app.add_option("--config", opt.config, "key = value file of plant and controller parameters")
      ->check(CLI::ExistingFile);
  app.add_option("--speed", opt.speed, "Simulated time runs K times faster than real time")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_flag("--exit-after-job", opt.exit_after_job, "Exit 0 when a job completes, 1 on a fault");
  app.add_option("--seed", opt.seed, "Seed for session ids and fault injection (0: random)");
  add_fault_options(app, "rx", "to the controller", opt.rx);
  add_fault_options(app, "tx", "to the host", opt.tx);
  app.add_option("--reset-at-index", opt.reset_at_index,
                 "Reset the controller once, right after code N-1 completes (code N is next)");
  CLI11_PARSE(app, argc, argv);
  try {
    return run(opt);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "sealsim: %s\n", e.what());
    return 2;
  }
}
