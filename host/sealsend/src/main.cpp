// sealsend: streams a codes file to the robot's controller over the framed serial protocol,
// exactly once, with the user in control (pause, resume, abort) and the robot left safe; and the
// machine verbs beside it (home, where, goto, jog, config), in machine coordinates.
#include <signal.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <optional>
#include <random>
#include <string>
#include <variant>
#include <vector>

#include "autoseal/codes_file.h"
#include "autoseal/sender/machine_frame.h"
#include "autoseal/sender/settings_table.h"
#include "autoseal/sender/exit_code.h"
#include "autoseal/sender/session.h"
#include "dry_run.h"
#include "job_log.h"
#include "job_prediction.h"
#include "job_runner.h"
#include "job_setup.h"
#include "machine_commands.h"
#include "machine_open.h"
#include "reporter.h"
#include "serial_port.h"

namespace {

using autoseal::sender::ExitCode;
using autoseal::sender::to_int;

constexpr const char* kFooter = R"(Verbs (a codes file named like a verb goes after --: sealsend --port P -- home):
  sealsend --port P home            find the home switches and set machine zero
  sealsend --port P where           state, homed, machine position (mm), switches, buttons
  sealsend --port P goto X Y        travel move to X Y mm from machine zero (valve closed)
  sealsend --port P jog             jog by hand in a terminal (arrows or h/j/k/l, 1/2/3 steps
                                    of 0.1/1/10 mm, c continuous, space stops, q leaves)
  sealsend --port P config          every setting with its value, range and meaning
  sealsend --port P config set NAME VALUE   change one (saved to EEPROM unless --no-save)
  sealsend --port P config save FILE / load FILE   `name value` lines; load checks them all first
A job starts where its file's header says (start_machine_mm: X Y), at --start X,Y, or (asked for
explicitly) --here; the whole path must lie inside the travel. Coordinates: X,Y in options, two
numbers after goto, X Y in the header; mm from machine zero.

Keys (when stdin is a terminal): p or space pauses and resumes, r resumes (also a feed hold on
the board), q aborts.
Signals: SIGINT (Ctrl-C), SIGTERM, SIGHUP abort (ABORT, wait for motors off), during a job and
         during any move; SIGUSR1 pauses, SIGUSR2 resumes a job.

Exit codes:
    0  done: every code executed, or the verb did what it says
    2  usage error: a bad option or malformed number, an unreadable or invalid codes or
       settings file (file:line named), a file made for another step size, a job without a
       start (header, --start or --here), a path or a goto target outside the travel (the
       first index leaving it named), an unknown setting or a value out of its range,
       jog without a terminal
    3  port error: missing, busy or unusable port, no controller answered, protocol mismatch
    4  controller fault or refusal, named: not homed, outside the travel, not at the start,
       busy; faults: soft limit, limit switch, homing failed, e-stop, stall, following
       error, internal; or the controller dropped the job or the move
    5  link lost mid-job or mid-move (no valid frame for the link timeout), or ABORT never
       confirmed
    6  controller reset mid-job (new session id): the last executed index is printed;
       continue with --resume-from once the robot is homed again
  130  aborted by the user (Ctrl-C, q) or with the board's abort button: ABORT sent or the
       job ended by the board, and motors off confirmed)";

struct Options {
  autoseal::sealsend::CommonOptions common;
  std::string file;
  uint32_t resume_from = 0;
  bool dry_run = false;
  std::string settings;  // --dry-run's settings file (`sealsend config save`)
  bool list = false;
  std::string start;  // X,Y
  bool here = false;
  bool home_first = false;
  std::string park;   // X,Y
  std::string job_log;  // --job-log FILE; "" for the machine's default
  bool no_job_log = false;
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

// A machine verb: opens the port, runs `verb` on it, closes it.
int with_machine(const Options& opt, const std::function<int(autoseal::sealsend::Machine&)>& verb) {
  return autoseal::sealsend::with_machine(opt.common, verb);
}

int usage_error(const std::string& text) {
  std::fprintf(stderr, "sealsend: error: %s\n", text.c_str());
  return to_int(ExitCode::kUsageOrBadFile);
}

// Adds the prediction with the controller's settings to the job's record and appends it to the
// machine's log; a problem is a warning, never a change to the job's exit code.
void append_job_log(std::optional<nlohmann::json>& record, const std::string& path, std::string problem,
                    const autoseal::sender::Job& job,
                    const std::vector<std::optional<int32_t>>& controller_settings,
                    autoseal::sealsend::Reporter& reporter) {
  using namespace autoseal;
  if (record && path.empty()) problem = "job log: no record written: " + problem;
  if (record && problem.empty()) {
    std::string why;
    const auto config = sealsend::config_of_settings(controller_settings, &why);
    try {
      if (config) {
        const std::vector<DirectionCode> codes(job.codes.begin() + job.first_index, job.codes.end());
        (*record)["predicted"] = sealsend::prediction_json(
            sealsend::predict_job(codes, *config, bead::DispenserParams{}), "the controller's");
      }
    } catch (const std::exception& e) {
      why = std::string("the prediction failed: ") + e.what();
    }
    if (!(*record).contains("predicted")) {
      (*record)["predicted"] = nullptr;
      (*record)["predicted_unavailable"] = why;
    }
    try {
      problem = sealsend::append_job_record(path, *record);
    } catch (const std::exception& e) {  // never the job's exit code
      problem = "job log " + path + " not written: " + e.what();
    }
    if (problem.empty()) {
      reporter.info("job record appended to " + path);
      return;
    }
  }
  if (!problem.empty()) reporter.warning("job_log", problem);
}

int run_job_command(const Options& opt) {
  using namespace autoseal;
  if (opt.list) return list_ports(opt.common.json);
  if (!opt.settings.empty() && !opt.dry_run) {
    return usage_error("--settings is the prediction's, with --dry-run (a job uses the controller's own)");
  }
  if (opt.file.empty()) {
    return usage_error("a codes file or a verb is required (sealsend --help)");
  }
  if (opt.dry_run && (!opt.job_log.empty() || opt.no_job_log)) {
    return usage_error("--job-log and --no-job-log are a job's: --dry-run runs none and logs nothing");
  }
  CodesFile file;
  std::string codes_bytes;  // the file as read, for the job log's hash
  try {
    file = read_codes_file(opt.file, &codes_bytes);
  } catch (const CodesFileError& e) {
    std::fprintf(stderr, "sealsend: error: %s\n", e.what());
    if (opt.common.json) {
      std::printf("%s\n", nlohmann::json{{"event", "error"}, {"exit_code", 2}, {"text", e.what()},
                                         {"line", e.line()}, {"column", e.column()}}
                              .dump()
                              .c_str());
    }
    return to_int(ExitCode::kUsageOrBadFile);
  }
  if (file.codes.size() > UINT32_MAX) {
    return usage_error(opt.file + ": too many codes (" + std::to_string(file.codes.size()) + ")");
  }
  if (opt.resume_from >= file.codes.size()) {
    char text[256];
    std::snprintf(text, sizeof text,
                  "--resume-from %u is past the job's last code (%s has %zu codes, indices 0..%zu)",
                  opt.resume_from, opt.file.c_str(), file.codes.size(), file.codes.size() - 1);
    return usage_error(text);
  }

  // Where the job starts.
  sealsend::JobStartRequest request;
  request.here = opt.here;
  request.home_first = opt.home_first;
  const char* start_source = "--here";
  if (!opt.start.empty() && opt.here) {
    return usage_error("--start and --here contradict each other: give one");
  }
  if (!opt.start.empty()) {
    std::string problem;
    const auto p = sender::parse_point_option(opt.start, &problem);
    if (!p) return usage_error("--start: " + problem);
    request.start = *p;
    start_source = "--start";
    if (file.start_machine_mm) {
      std::fprintf(stderr, "sealsend: --start %s replaces the file's start_machine_mm %g %g\n",
                   opt.start.c_str(), file.start_machine_mm->x, file.start_machine_mm->y);
    }
  } else if (!opt.here && file.start_machine_mm) {
    request.start = sender::MachineMm{file.start_machine_mm->x, file.start_machine_mm->y};
    request.from_header = true;
    start_source = "the header's start_machine_mm";
  } else if (!opt.here) {
    return usage_error(
        opt.file + " says nowhere where the job starts. Give the start in one of three ways: the "
        "file's header `# start_machine_mm: X Y` (mm from machine zero), --start X,Y, or --here "
        "to run from wherever the carriage is");
  }
  if (!opt.park.empty()) {
    std::string problem;
    const auto p = sender::parse_point_option(opt.park, &problem);
    if (!p) return usage_error("--park: " + problem);
    request.park = *p;
  }

  if (opt.dry_run) {
    sealsend::DryRunOptions dry;
    dry.first_index = opt.resume_from;
    dry.json = opt.common.json;
    dry.verbose = opt.common.verbose;
    dry.start = request.start;
    dry.start_source = start_source;
    if (!opt.settings.empty()) {
      sealsend::Reporter reporter(autoseal::sealsend::reporter_options(opt.common, false));
      std::vector<sender::SettingAssignment> assignments;
      if (const int rc = sealsend::check_config_file(opt.settings, reporter, &assignments); rc != 0) return rc;
      const auto config = sealsend::config_of(assignments);
      if (const auto* refused = std::get_if<size_t>(&config); refused != nullptr && *refused < assignments.size()) {
        return usage_error(opt.settings + ":" + std::to_string(assignments[*refused].line) +
                           ": the controller refuses this value");
      }
      if (std::holds_alternative<size_t>(config)) {
        return usage_error(opt.settings + ": the settings do not go together (the geometry's counts per "
                           "step, a speed in counts per tick, or the travel's length is out of range)");
      }
      dry.settings = std::get<core::ControllerConfig>(config);
      dry.settings_source = opt.settings;
    } else if (!opt.common.json) {
      std::fprintf(stderr, "sealsend: warning: --dry-run predicts with the default settings; the "
                           "controller's may differ (sealsend config save FILE, then --settings FILE)\n");
    }
    return sealsend::dry_run(opt.file, file, dry);
  }

  sealsend::Reporter reporter(autoseal::sealsend::reporter_options(opt.common, false));
  std::string port_name;
  int open_code = 0;
  std::optional<sealsend::SerialPort> port;
  if (!autoseal::sealsend::open_port(opt.common, reporter, port, &port_name, &open_code)) {
    reporter.close_output();
    return open_code;
  }
  reporter.info("opened " + port_name + " at " + std::to_string(opt.common.baud) + " baud 8N1 (" +
                port->configured_by() + "); waiting for the controller's HELLO");
  sealsend::Machine machine(opt.common, reporter, *port, static_cast<uint8_t>(std::random_device{}()));

  // The job log: this machine's file (or --job-log), and the controller's settings for the
  // record's prediction, read before the job.
  const bool log_job = !opt.no_job_log;
  sealsend::JobFacts facts;
  std::string log_path = opt.job_log;
  std::string log_problem;
  std::vector<std::optional<int32_t>> controller_settings;
  if (log_job) {
    facts.machine = sealsend::machine_identity(port->usb_serial(), port_name);
    if (log_path.empty()) log_path = sealsend::default_job_log_path(facts.machine.name, &log_problem);
    std::error_code ec;
    facts.codes_path = std::filesystem::absolute(opt.file, ec).lexically_normal().string();
    facts.codes_bytes = codes_bytes;
    facts.file = &file;
    facts.port = port_name;
  }

  sender::Job job;
  job.codes = file.codes;
  job.first_index = opt.resume_from;
  job.step_mm = file.step_mm;
  int exit_code = sealsend::prepare_job(machine, opt.file, file, request, &job,
                                        log_job ? &controller_settings : nullptr);
  if (exit_code != 0) {
    port.reset();
    reporter.close_output();
    return exit_code;
  }
  // Where code 0 starts, for the resume command (the same start, whatever --here found).
  const sender::LatticePoint walked = sender::position_before(file.codes, 0, job.first_index, {0, 0});
  const double step_mm = static_cast<double>(file.step_mm.value_or(1.25));
  char start_option[96];
  std::snprintf(start_option, sizeof start_option, " --start %.4f,%.4f",
                (job.start_x_steps - walked.x) * step_mm, (job.start_y_steps - walked.y) * step_mm);

  sealsend::RunnerOptions runner;
  // Keys only when we own the terminal: a background job reading it would be stopped (SIGTTIN).
  runner.keyboard = !opt.common.no_keys && ::isatty(STDIN_FILENO) == 1 &&
                    ::tcgetpgrp(STDIN_FILENO) == ::getpgrp();
  sealsend::JobTrace trace;
  if (log_job) runner.job_watcher = &trace;
  std::optional<nlohmann::json> record;
  bool done = false;
  uint8_t next_seq = machine.next_seq();
  facts.start = sealsend::WallClock::now();
  const auto session_began = std::chrono::steady_clock::now();
  sealsend::run_job(*port, job, machine.stream_options(), reporter, runner,
                    [&](const sender::StreamSession& session) {
                      const sender::Outcome& o = session.outcome();
                      std::string resume;
                      if (o.code != ExitCode::kDone && o.job_started && o.done_index < session.end_index()) {
                        resume = "sealsend --port " + quote(opt.common.port) +
                                 (opt.common.baud != 115200 ? " --baud " + std::to_string(opt.common.baud) : "") +
                                 (o.code == ExitCode::kControllerFault ? " --clear-fault" : "") +
                                 " --home" +  // a reset or a limit fault loses the homing
                                 (request.from_header ? "" : start_option) +
                                 " --resume-from " + std::to_string(o.done_index) + " " +
                                 quote(opt.file);
                      }
                      reporter.summary(session, resume);
                      if (log_job) {
                        facts.end = sealsend::WallClock::now();
                        facts.session_s =
                            std::chrono::duration<double>(std::chrono::steady_clock::now() - session_began).count();
                        facts.resume_command = resume;
                        try {
                          record = sealsend::job_record(facts, session, trace);
                        } catch (const std::exception& e) {
                          log_problem = std::string("job log: no record written: ") + e.what();
                        }
                      }
                      exit_code = to_int(o.code);
                      done = o.code == ExitCode::kDone;
                      next_seq = session.next_seq();
                    });
  machine.note_seq(next_seq);
  if (done && request.park) exit_code = sealsend::park_after_job(machine, *request.park);
  // The job is over and the motors are off: close the port, write the job's record, then wait
  // (here only) for the reader of stdout and stderr to take the summary, or to be gone.
  port.reset();
  if (log_job) append_job_log(record, log_path, log_problem, job, controller_settings, reporter);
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
      "over the autoseal serial protocol, exactly once, and leave the robot safe; home, locate, "
      "move, jog and configure the machine."};
  app.footer(kFooter);
  app.fallthrough();
  app.require_subcommand(0, 1);
  Options opt;
  autoseal::sealsend::CommonOptions& c = opt.common;
  app.add_option("file", opt.file,
                 "Codes file: `# key: value` header + one code per line, or bare digits 0..8 (after "
                 "-- when it is named like a verb)");
  app.add_option("--port,-p", c.port,
                 "Serial port of the controller, e.g. /dev/ttyACM0, or `auto` for the one likely "
                 "controller (Arduino, CH340, FTDI, CP210x USB IDs)");
  app.add_option("--baud,-b", c.baud, "Line rate, raw 8N1, no flow control")
      ->capture_default_str()
      ->check(CLI::Range(1200u, 4000000u));
  app.add_option("--resume-from", opt.resume_from,
                 "Start at code index N (START{N, end}) after a reset, fault or abort: travels to "
                 "where code N starts first; never done automatically")
      ->capture_default_str();
  app.add_option("--start", opt.start,
                 "X,Y: the job's start in mm from machine zero (instead of the header's "
                 "start_machine_mm); rounded to the step lattice, said when that moves it");
  app.add_flag("--here", opt.here,
               "Run the job from wherever the carriage is (its nearest lattice point)");
  app.add_flag("--home", opt.home_first, "Home first when the controller is not homed");
  app.add_option("--park", opt.park, "X,Y: travel there (mm) after the job is done");
  app.add_flag("--dry-run", opt.dry_run,
               "Check the file, show the travel, the start and what would be sent, and predict the "
               "job's time and bead (the firmware core's path reference and valve rule); no port");
  app.add_option("--settings", opt.settings,
                 "With --dry-run: the controller's settings from FILE (written by `sealsend config save`) "
                 "for the prediction, instead of the defaults");
  CLI::Option* job_log = app.add_option(
      "--job-log", opt.job_log,
      "FILE: append the job's record (one JSON line) here instead of the machine's own log, "
      "$XDG_STATE_HOME/autoseal/jobs/<machine>.jsonl (else ~/.local/state/...)");
  app.add_flag("--no-job-log", opt.no_job_log, "Write no record of the job")->excludes(job_log);
  app.add_flag("--list", opt.list, "List serial ports (USB VID:PID, serial number, description)");
  app.add_flag("--json", c.json, "Machine-readable JSON events on stdout, one per line");
  app.add_flag("-v,--verbose", c.verbose, "Hex-dump every frame sent and received on stderr");
  app.add_flag("--clear-fault", c.clear_fault,
               "If the controller is in FAULT when we connect, send CLEAR_FAULT (after you removed the cause)");
  app.add_flag("--no-keys", c.no_keys, "Do not read keys from the terminal");
  app.add_option("--connect-timeout", c.connect_timeout_s,
                 "Seconds to wait for the controller's HELLO after opening the port")
      ->capture_default_str()
      ->check(CLI::Range(0.5, 60.0));
  app.add_option("--link-timeout", c.link_timeout_s,
                 "Seconds without a valid frame from the controller before the link counts as lost")
      ->capture_default_str()
      ->check(CLI::Range(0.5, 60.0));

  CLI::App* home = app.add_subcommand("home", "Find the home switches (Y, then X) and set machine zero");
  CLI::App* where = app.add_subcommand("where", "Show the state, homed, machine position, switches and buttons");
  std::string goto_x, goto_y;
  CLI::App* go = app.add_subcommand("goto", "Travel move to X Y (mm from machine zero), valve closed, nozzle up");
  go->add_option("X", goto_x, "X in mm")->required();
  go->add_option("Y", goto_y, "Y in mm")->required();
  CLI::App* jog = app.add_subcommand("jog", "Jog by hand in a terminal (refused without one)");
  CLI::App* config = app.add_subcommand("config", "List the controller's settings; set, save or load them");
  config->require_subcommand(0, 1);
  std::string set_name, set_value, config_file;
  bool no_save = false;
  CLI::App* config_set = config->add_subcommand("set", "Set NAME to VALUE (range-checked) and save it to EEPROM");
  config_set->add_option("NAME", set_name, "A setting's name (sealsend config lists them)")->required();
  config_set->add_option("VALUE", set_value, "Its new value, a whole number in its range")->required();
  config_set->add_flag("--no-save", no_save, "Change it in RAM only (lost at the next reset)");
  CLI::App* config_save = config->add_subcommand("save", "Write every setting to FILE (`name value` lines)");
  config_save->add_option("FILE", config_file, "The settings file to write")->required();
  CLI::App* config_load = config->add_subcommand("load", "Check every line of FILE, then set them all and save to EEPROM");
  config_load->add_option("FILE", config_file, "A settings file (`name value` lines)")->required();
  for (CLI::App* sub : {home, where, go, jog, config, config_set, config_save, config_load}) sub->fallthrough();

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : to_int(ExitCode::kUsageOrBadFile);
  }
  try {
    using autoseal::sealsend::Machine;
    const bool verb = !app.get_subcommands().empty();
    if (verb && (!opt.file.empty() || opt.dry_run || !opt.start.empty() || opt.here || !opt.park.empty() ||
                 opt.resume_from != 0)) {
      return usage_error("a codes file and the job's options (--start, --here, --park, --resume-from, "
                         "--dry-run) do not go with a verb; a codes file named like a verb goes after --");
    }
    if (home->parsed()) return with_machine(opt, [](Machine& m) { return autoseal::sealsend::home_command(m); });
    if (where->parsed()) return with_machine(opt, [](Machine& m) { return autoseal::sealsend::where_command(m); });
    if (go->parsed()) {
      if (!autoseal::sender::parse_mm(goto_x) || !autoseal::sender::parse_mm(goto_y)) {
        return usage_error("goto: expected two numbers X Y in mm (e.g. `sealsend goto 120 80.5`), found '" +
                           goto_x + "' '" + goto_y + "'");
      }
      return with_machine(opt, [&](Machine& m) { return autoseal::sealsend::goto_command(m, goto_x, goto_y); });
    }
    if (jog->parsed()) {
      if (::isatty(STDIN_FILENO) != 1 || c.no_keys) {
        return usage_error(
            "jog needs a terminal: it reads arrow keys from stdin, which is not a terminal here "
            "(or --no-keys was given). In scripts use `sealsend goto X Y`");
      }
      return with_machine(opt, [](Machine& m) { return autoseal::sealsend::jog_command(m); });
    }
    if (config_set->parsed()) {
      autoseal::sealsend::Reporter check(autoseal::sealsend::reporter_options(c, true));
      const int code = autoseal::sealsend::check_config_set(set_name, set_value, check);
      check.close_output();
      if (code != 0) return code;
      return with_machine(opt, [&](Machine& m) {
        return autoseal::sealsend::config_set_command(m, set_name, set_value, !no_save);
      });
    }
    if (config_save->parsed()) {
      return with_machine(opt, [&](Machine& m) { return autoseal::sealsend::config_save_command(m, config_file); });
    }
    if (config_load->parsed()) {
      autoseal::sealsend::Reporter check(autoseal::sealsend::reporter_options(c, true));
      std::vector<autoseal::sender::SettingAssignment> assignments;
      const int code = autoseal::sealsend::check_config_file(config_file, check, &assignments);
      check.close_output();
      if (code != 0) return code;
      return with_machine(opt, [&](Machine& m) { return autoseal::sealsend::config_load_command(m, config_file); });
    }
    if (config->parsed()) {
      return with_machine(opt, [](Machine& m) { return autoseal::sealsend::config_list_command(m); });
    }
    return run_job_command(opt);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "sealsend: internal error: %s\n", e.what());
    return to_int(ExitCode::kPortError);
  }
}
