// sealsend: streams a codes file to the robot's controller over the framed serial protocol,
// exactly once, with the user in control (pause, resume, abort) and the robot left safe.
#include <signal.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <random>
#include <string>

#include "autoseal/codes_file.h"
#include "autoseal/sender/exit_code.h"
#include "autoseal/sender/session.h"
#include "dry_run.h"
#include "job_runner.h"
#include "reporter.h"
#include "serial_port.h"

namespace {

using autoseal::sender::ExitCode;
using autoseal::sender::to_int;

constexpr const char* kFooter = R"(Keys (when stdin is a terminal): p or space pauses and resumes, q aborts.
Signals: SIGINT (Ctrl-C), SIGTERM, SIGHUP abort (ABORT, wait for motors off);
         SIGUSR1 pauses, SIGUSR2 resumes.

Exit codes:
    0  done: every code executed
    2  usage error, unreadable or invalid codes file, or a file made for another step size
    3  port error: missing, busy or unusable port, no controller answered, protocol mismatch
    4  controller fault (named), or the controller dropped the job
    5  link lost mid-job (no valid frame for the link timeout), or ABORT never confirmed
    6  controller reset mid-job (new session id): the last executed index is printed;
       continue with --resume-from once the robot is back in place
  130  aborted by the user: ABORT sent and motors off confirmed)";

struct Options {
  std::string file;
  std::string port;
  uint32_t baud = 115200;
  uint32_t resume_from = 0;
  bool dry_run = false;
  bool list = false;
  bool json = false;
  bool verbose = false;
  bool clear_fault = false;
  bool no_keys = false;
  double connect_timeout_s = 3.0;
  double link_timeout_s = 2.0;
};

std::string quote(const std::string& s) {
  if (s.find_first_of(" \t'\"$\\") == std::string::npos) return s;
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

int list_ports(bool json) {
  try {
    const auto ports = autoseal::sealsend::list_ports();
    if (json) {
      nlohmann::json j = nlohmann::json::array();
      for (const auto& p : ports) {
        nlohmann::json e = {{"name", p.name}, {"description", p.description},
                            {"transport", p.transport}, {"likely_controller", p.likely_controller}};
        if (p.usb_vid >= 0) {
          char id[16];
          std::snprintf(id, sizeof id, "%04x:%04x", p.usb_vid, p.usb_pid);
          e["usb_vid_pid"] = id;
          e["serial"] = p.serial;
          e["manufacturer"] = p.manufacturer;
          e["product"] = p.product;
        }
        j.push_back(e);
      }
      std::printf("%s\n", nlohmann::json{{"event", "ports"}, {"ports", j}}.dump().c_str());
      return 0;
    }
    if (ports.empty()) std::printf("no serial ports found\n");
    for (const auto& p : ports) {
      std::printf("%-16s %-9s", p.name.c_str(), p.transport.c_str());
      if (p.usb_vid >= 0) {
        std::printf(" %04x:%04x serial %-20s", p.usb_vid, p.usb_pid,
                    p.serial.empty() ? "-" : p.serial.c_str());
      }
      std::printf(" %s%s\n", p.description.c_str(), p.likely_controller ? "  [likely controller]" : "");
    }
    return 0;
  } catch (const autoseal::sealsend::PortError& e) {
    std::fprintf(stderr, "sealsend: error: %s\n", e.what());
    return to_int(ExitCode::kPortError);
  }
}

int run(const Options& opt) {
  using namespace autoseal;
  if (opt.list) return list_ports(opt.json);
  if (opt.file.empty()) {
    std::fprintf(stderr, "sealsend: error: a codes file is required (sealsend --help)\n");
    return to_int(ExitCode::kUsageOrBadFile);
  }
  CodesFile file;
  try {
    file = read_codes_file(opt.file);
  } catch (const CodesFileError& e) {
    std::fprintf(stderr, "sealsend: error: %s\n", e.what());
    if (opt.json) {
      std::printf("%s\n", nlohmann::json{{"event", "error"}, {"exit_code", 2}, {"text", e.what()},
                                         {"line", e.line()}, {"column", e.column()}}
                              .dump()
                              .c_str());
    }
    return to_int(ExitCode::kUsageOrBadFile);
  }
  if (file.codes.size() > UINT32_MAX) {
    std::fprintf(stderr, "sealsend: error: %s: too many codes (%zu)\n", opt.file.c_str(),
                 file.codes.size());
    return to_int(ExitCode::kUsageOrBadFile);
  }
  if (opt.resume_from >= file.codes.size()) {
    std::fprintf(stderr,
                 "sealsend: error: --resume-from %u is past the job's last code (%s has %zu codes, "
                 "indices 0..%zu)\n",
                 opt.resume_from, opt.file.c_str(), file.codes.size(), file.codes.size() - 1);
    return to_int(ExitCode::kUsageOrBadFile);
  }
  if (opt.dry_run) {
    return sealsend::dry_run(opt.file, file, {opt.resume_from, opt.json, opt.verbose});
  }
  if (opt.port.empty()) {
    std::fprintf(stderr, "sealsend: error: --port is required (a device, or auto; --list shows "
                         "the ports; --dry-run needs none)\n");
    return to_int(ExitCode::kUsageOrBadFile);
  }

  sealsend::ReporterOptions reporter_options;
  reporter_options.json = opt.json;
  reporter_options.verbose = opt.verbose;
  reporter_options.tty = ::isatty(STDOUT_FILENO) == 1;
  sealsend::Reporter reporter(reporter_options);

  std::string port_name = opt.port;
  std::optional<sealsend::SerialPort> port;
  try {
    if (port_name == "auto") {
      port_name = sealsend::find_controller_port();
      reporter.info("--port auto: using " + port_name);
    }
    port.emplace(port_name, opt.baud);
  } catch (const sealsend::PortError& e) {
    reporter.error(e.what());
    return to_int(ExitCode::kPortError);
  }
  reporter.info("opened " + port_name + " at " + std::to_string(opt.baud) + " baud 8N1 (" +
                port->configured_by() + "); waiting for the controller's HELLO");

  sender::Job job;
  job.codes = file.codes;
  job.first_index = opt.resume_from;
  job.step_mm = file.step_mm;
  sender::SessionOptions options;
  options.first_seq = static_cast<uint8_t>(std::random_device{}());
  options.clear_fault = opt.clear_fault;
  options.timing.connect_timeout = std::chrono::milliseconds(
      static_cast<int64_t>(opt.connect_timeout_s * 1000.0));
  options.timing.link_timeout =
      std::chrono::milliseconds(static_cast<int64_t>(opt.link_timeout_s * 1000.0));
  options.timing.command_timeout = options.timing.link_timeout;

  sealsend::RunnerOptions runner;
  // Keys only when we own the terminal: a background job reading it would be stopped (SIGTTIN).
  runner.keyboard = !opt.no_keys && ::isatty(STDIN_FILENO) == 1 &&
                    ::tcgetpgrp(STDIN_FILENO) == ::getpgrp();

  int exit_code = 0;
  sealsend::run_job(*port, job, options, reporter, runner,
                    [&](const sender::StreamSession& session) {
                      const sender::Outcome& o = session.outcome();
                      std::string resume;
                      if (o.code != ExitCode::kDone && o.job_started && o.done_index < session.end_index()) {
                        resume = "sealsend --port " + quote(opt.port) +
                                 (opt.baud != 115200 ? " --baud " + std::to_string(opt.baud) : "") +
                                 (o.code == ExitCode::kControllerFault ? " --clear-fault" : "") +
                                 " --resume-from " + std::to_string(o.done_index) + " " +
                                 quote(opt.file);
                      }
                      reporter.summary(session, resume);
                      exit_code = to_int(o.code);
                    });
  // The job is over and the motors are off: close the port, then wait (here only) for the reader
  // of stdout and stderr to take the summary, or to be gone.
  port.reset();
  reporter.close_output();
  return exit_code;
}

}  // namespace

int main(int argc, char** argv) {
  // A reader that is gone (the pager quit) or a port that hangs up is an error to report, never
  // the end of the process while the controller may still be moving.
  ::signal(SIGPIPE, SIG_IGN);
  CLI::App app{
      "sealsend: stream a codes file (CODES.txt from sealpath) to the sealant robot's controller "
      "over the autoseal serial protocol, exactly once, and leave the robot safe."};
  app.footer(kFooter);
  Options opt;
  app.add_option("file", opt.file, "Codes file: `# key: value` header + one code per line, or bare digits 0..8");
  app.add_option("--port,-p", opt.port,
                 "Serial port of the controller, e.g. /dev/ttyACM0, or `auto` for the one likely "
                 "controller (Arduino, CH340, FTDI, CP210x USB IDs)");
  app.add_option("--baud,-b", opt.baud, "Line rate, raw 8N1, no flow control")
      ->capture_default_str()
      ->check(CLI::Range(1200u, 4000000u));
  app.add_option("--resume-from", opt.resume_from,
                 "Start at code index N (START{N, end}) after a reset, fault or abort, once the "
                 "robot is back at the start of code N; never done automatically")
      ->capture_default_str();
  app.add_flag("--dry-run", opt.dry_run, "Check the file and show what would be sent; no port");
  app.add_flag("--list", opt.list, "List serial ports (USB VID:PID, serial number, description)");
  app.add_flag("--json", opt.json, "Machine-readable JSON events on stdout, one per line");
  app.add_flag("-v,--verbose", opt.verbose, "Hex-dump every frame sent and received on stderr");
  app.add_flag("--clear-fault", opt.clear_fault,
               "If the controller is in FAULT when we connect, send CLEAR_FAULT (after you removed the cause)");
  app.add_flag("--no-keys", opt.no_keys, "Do not read keys from the terminal");
  app.add_option("--connect-timeout", opt.connect_timeout_s,
                 "Seconds to wait for the controller's HELLO after opening the port")
      ->capture_default_str()
      ->check(CLI::Range(0.5, 60.0));
  app.add_option("--link-timeout", opt.link_timeout_s,
                 "Seconds without a valid frame from the controller before the link counts as lost")
      ->capture_default_str()
      ->check(CLI::Range(0.5, 60.0));
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : to_int(ExitCode::kUsageOrBadFile);
  }
  try {
    return run(opt);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "sealsend: internal error: %s\n", e.what());
    return to_int(ExitCode::kPortError);
  }
}
