// sealsend's machine verbs beside the job (machine_commands.h).
#include "machine_commands.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "autoseal/atomic_write.h"
#include "autoseal/sender/settings_table.h"
#include "autoseal/sender/text_format.h"
#include "jog_terminal.h"

namespace autoseal::sealsend {

namespace {

using sender::ExitCode;
using sender::format;
using sender::MachineGeometry;
using sender::MachineMm;
using sender::MachineOp;
using sender::to_int;

std::chrono::milliseconds ms_of_s(double s) {
  return std::chrono::milliseconds(static_cast<int64_t>(s * 1000.0));
}

MachineMm position_mm(const StatusMsg& s, const MachineGeometry& g) {
  return {g.mm_of_counts(s.machine_x_counts), g.mm_of_counts(s.machine_y_counts)};
}

bool pressed(const StatusMsg& s, LimitSwitchId id) { return (s.inputs & limit_switch_bit(id)) != 0; }



}  // namespace

// The controller's list has the length this sealsend knows: the ids mean the same names.
std::optional<std::string> settings_list_mismatch(const std::optional<HelloMsg>& hello) {
  const size_t known = sender::settings_table().size();
  if (hello && hello->settings_count != known) {
    return format("the controller has %u settings, this sealsend knows %zu: firmware and sealsend "
                  "come from different versions; update one of them",
                  hello->settings_count, known);
  }
  return std::nullopt;
}

// --- the port's sessions --------------------------------------------------------------------------

sender::MachineOptions Machine::machine_options() const {
  sender::MachineOptions o;
  o.first_seq = next_seq_;
  o.clear_fault = options_.clear_fault;
  o.timing.connect_timeout = ms_of_s(options_.connect_timeout_s);
  o.timing.command_timeout = ms_of_s(options_.link_timeout_s);
  if (talked_) o.timing.connect_probe_after = std::chrono::milliseconds(0);
  return o;
}

sender::SessionOptions Machine::stream_options() const {
  sender::SessionOptions o;
  o.first_seq = next_seq_;
  o.clear_fault = false;  // the machine session before the job cleared it when asked
  o.timing.connect_timeout = ms_of_s(options_.connect_timeout_s);
  o.timing.link_timeout = ms_of_s(options_.link_timeout_s);
  o.timing.command_timeout = o.timing.link_timeout;
  if (talked_) o.timing.connect_probe_after = std::chrono::milliseconds(0);
  return o;
}

MachineRun Machine::run(const MachineHooks& hooks, bool keyboard, bool keep_going) {
  sender::MachineOptions o = machine_options();
  o.refusals_end_session = !keep_going;
  RunnerOptions runner;
  runner.keyboard = keyboard;
  MachineRun r = run_machine(port_, o, reporter_, reporter_, runner, hooks);
  note_seq(r.next_seq);
  return r;
}

MachineRun Machine::run_ops(const std::vector<MachineOp>& ops) {
  bool queued = false;
  MachineHooks hooks;
  hooks.when_idle = [&](sender::MachineSession& session, sender::TimePoint now) {
    if (!queued) {
      queued = true;
      for (const MachineOp& op : ops) session.enqueue(op, now);
      if (!session.idle()) {
        session.close(now);
        return;
      }
    }
    session.close(now);
  };
  return run(hooks);
}

int finish_verb(Reporter& reporter, const char* verb, const sender::MachineOutcome& outcome,
                const std::string& done_text) {
  const int code = to_int(outcome.code);
  nlohmann::json j = {{"event", "result"},
                      {"verb", verb},
                      {"exit_code", code},
                      {"result", sender::exit_code_name(outcome.code)},
                      {"message", outcome.code == ExitCode::kDone ? done_text : outcome.message},
                      {"motors_off_confirmed", outcome.motors_off_confirmed}};
  if (outcome.refusal) j["refusal"] = nak_reason_name(*outcome.refusal);
  if (outcome.fault) {
    j["fault"] = fault_code_name(*outcome.fault);
    j["fault_text"] = fault_description(*outcome.fault, outcome.internal_fault, outcome.fault_detail);
  }
  reporter.event(j);
  if (outcome.code == ExitCode::kDone) {
    if (!done_text.empty() && !reporter.options().json) reporter.info(done_text);
  } else {
    reporter.error(outcome.message);
  }
  return code;
}

// --- home, where, goto ------------------------------------------------------------------------------

int home_command(Machine& machine) {
  const MachineRun r = machine.run_ops({MachineOp::home(), MachineOp::status()});
  std::string text = "homed";
  if (r.outcome.code == ExitCode::kDone && r.status && r.hello) {
    const MachineGeometry g = MachineGeometry::of(*r.hello);
    text = "the carriage is at " + sender::mm_text(position_mm(*r.status, g)) + " in the travel " +
           g.travel_text();
  }
  return finish_verb(machine.reporter(), "home", r.outcome, text);
}

int where_command(Machine& machine) {
  const MachineRun r = machine.run_ops({});
  if (r.outcome.code != ExitCode::kDone || !r.status || !r.hello) {
    return finish_verb(machine.reporter(), "where", r.outcome, "");
  }
  const StatusMsg& s = *r.status;
  const MachineGeometry g = MachineGeometry::of(*r.hello);
  const MachineMm p = position_mm(s, g);
  const bool homed = (s.flags & kFlagHomed) != 0;
  Reporter& out = machine.reporter();
  if (out.options().json) {
    nlohmann::json j = {
        {"event", "where"},
        {"state", controller_state_name(s.state)},
        {"homed", homed},
        {"x_mm", p.x},
        {"y_mm", p.y},
        {"machine_counts", {s.machine_x_counts, s.machine_y_counts}},
        {"travel_mm", {g.travel_x_mm, g.travel_y_mm}},
        {"switches",
         {{"x_min", pressed(s, LimitSwitchId::kXMin)}, {"x_max", pressed(s, LimitSwitchId::kXMax)},
          {"y_min", pressed(s, LimitSwitchId::kYMin)}, {"y_max", pressed(s, LimitSwitchId::kYMax)}}},
        {"buttons",
         {{"cycle_start", (s.inputs & kInputCycleStart) != 0},
          {"feed_hold", (s.inputs & kInputFeedHold) != 0},
          {"abort", (s.inputs & kInputAbort) != 0}}},
        {"estop", (s.inputs & kInputEstop) != 0},
        {"valve_open", (s.flags & kFlagValveOpen) != 0},
        {"nozzle_down", (s.flags & kFlagNozzleDown) != 0},
        {"fault", fault_code_name(s.fault)},
        {"fault_text", fault_description(s.fault, s.internal_fault, s.fault_detail)},
        {"settings_origin", settings_origin_name(s.settings_origin)},
        {"settings_unsaved", (s.flags & kFlagSettingsUnsaved) != 0},
        {"job_end", job_end_name(s.job_end)}};
    out.event(j);
  } else {
    auto sw = [&](LimitSwitchId id) { return pressed(s, id) ? "PRESSED" : "released"; };
    auto button = [&](uint8_t bit) { return (s.inputs & bit) != 0 ? "pressed" : "released"; };
    std::string text = format("state:     %s%s\n", controller_state_name(s.state),
                              s.state == ControllerState::kFault
                                  ? format(" (%s)", fault_description(s.fault, s.internal_fault,
                                                                      s.fault_detail)).c_str()
                                  : "");
    text += format("homed:     %s\n", homed ? "yes" : "no (positions are from where it powered up; `sealsend home`)");
    text += format("position:  X %.3f mm, Y %.3f mm (%d, %d counts) in the travel %s\n", p.x, p.y,
                   s.machine_x_counts, s.machine_y_counts, g.travel_text().c_str());
    text += format("switches:  X-min %s, X-max %s, Y-min %s, Y-max %s\n", sw(LimitSwitchId::kXMin),
                   sw(LimitSwitchId::kXMax), sw(LimitSwitchId::kYMin), sw(LimitSwitchId::kYMax));
    text += format("buttons:   cycle start %s, feed hold %s, abort %s; e-stop %s\n",
                   button(kInputCycleStart), button(kInputFeedHold), button(kInputAbort),
                   (s.inputs & kInputEstop) != 0 ? "PRESSED" : "released");
    text += format("outputs:   valve %s, nozzle %s\n", (s.flags & kFlagValveOpen) ? "open" : "closed",
                   (s.flags & kFlagNozzleDown) ? "down" : "up");
    text += format("settings:  %s%s\n", settings_origin_name(s.settings_origin),
                   (s.flags & kFlagSettingsUnsaved) ? ", changed and not saved" : "");
    out.text(text);
  }
  return to_int(ExitCode::kDone);
}

TravelRun travel_to(Machine& machine, MachineMm target, const char* what, const char* refused,
                    const char* doing, bool query_after) {
  Reporter& out = machine.reporter();
  std::optional<LocalEnding> local;
  bool queued = false;
  MachineHooks hooks;
  hooks.when_idle = [&](sender::MachineSession& session, sender::TimePoint now) {
    if (queued) {
      session.close(now);
      return;
    }
    queued = true;
    const MachineGeometry g = *session.geometry();
    const auto tx = g.counts_of_mm(target.x);
    const auto ty = g.counts_of_mm(target.y);
    if (!g.inside_mm(target) || !tx || !ty) {
      local = LocalEnding{to_int(ExitCode::kUsageOrBadFile),
                          format("%s %s is outside the travel %s; %s", what,
                                 sender::mm_text(target).c_str(), g.travel_text().c_str(), refused)};
      session.close(now);
      return;
    }
    out.info(std::string(doing) + " " + sender::mm_text(target) + " (valve closed, nozzle up)");
    session.enqueue(MachineOp::move_to(*tx, *ty), now);
    if (query_after) session.enqueue(MachineOp::status(), now);
  };
  TravelRun result{machine.run(hooks), std::nullopt};
  if (local && result.run.outcome.code == ExitCode::kDone) result.refused = local;
  return result;
}

int goto_command(Machine& machine, const std::string& x_text, const std::string& y_text) {
  Reporter& out = machine.reporter();
  const auto x = sender::parse_mm(x_text);
  const auto y = sender::parse_mm(y_text);
  if (!x || !y) {
    out.error(format("goto: expected two numbers X Y in mm (e.g. `sealsend goto 120 80.5`), found "
                     "'%s' '%s'",
                     x_text.c_str(), y_text.c_str()));
    return to_int(ExitCode::kUsageOrBadFile);
  }
  const TravelRun travel =
      travel_to(machine, MachineMm{*x, *y}, "goto", "nothing moved", "travelling to", true);
  const MachineRun& r = travel.run;
  if (travel.refused) {
    out.error(travel.refused->message);
    out.event({{"event", "result"}, {"verb", "goto"}, {"exit_code", travel.refused->code},
               {"message", travel.refused->message}});
    return travel.refused->code;
  }
  std::string text = "arrived";
  if (r.status && r.hello) {
    text = "arrived at " + sender::mm_text(position_mm(*r.status, MachineGeometry::of(*r.hello)));
  }
  return finish_verb(out, "goto", r.outcome, text);
}

int jog_command(Machine& machine) {
  if (::isatty(STDIN_FILENO) != 1 || machine.options().no_keys) {
    machine.reporter().error(
        "jog needs a terminal: it reads arrow keys from stdin, which is not a terminal here. In "
        "scripts use `sealsend goto X Y`");
    return to_int(ExitCode::kUsageOrBadFile);
  }
  return run_jog_terminal(machine);
}

// --- config -----------------------------------------------------------------------------------------

int check_config_set(const std::string& name, const std::string& value, Reporter& reporter) {
  const sender::SettingInfo* s = sender::find_setting(name);
  if (s == nullptr) {
    reporter.error(format("config set: unknown setting '%s' (`sealsend config` lists every "
                          "setting with its range)",
                          name.c_str()));
    return to_int(ExitCode::kUsageOrBadFile);
  }
  std::string problem;
  if (!sender::parse_setting_value(*s, value, &problem)) {
    reporter.error("config set: " + problem);
    return to_int(ExitCode::kUsageOrBadFile);
  }
  return 0;
}

int check_config_file(const std::string& file, Reporter& reporter,
                      std::vector<sender::SettingAssignment>* assignments) {
  std::ifstream in(file, std::ios::binary);
  if (!in) {
    reporter.error(format("config load: %s: cannot open the file", file.c_str()));
    return to_int(ExitCode::kUsageOrBadFile);
  }
  std::stringstream text;
  text << in.rdbuf();
  const sender::SettingsFile parsed = sender::parse_settings_file(text.str(), file);
  if (!parsed.errors.empty()) {
    for (const std::string& e : parsed.errors) reporter.error(e);
    reporter.error(format("config load: %zu bad line%s in %s; nothing was written", parsed.errors.size(),
                          parsed.errors.size() == 1 ? "" : "s", file.c_str()));
    return to_int(ExitCode::kUsageOrBadFile);
  }
  if (parsed.assignments.empty()) {
    reporter.error(format("config load: %s holds no settings; nothing was written", file.c_str()));
    return to_int(ExitCode::kUsageOrBadFile);
  }
  *assignments = parsed.assignments;
  return 0;
}

namespace {

// Every setting's value from the controller (GET_SETTING for each id).
MachineRun read_all_settings(Machine& machine, std::optional<std::string>* mismatch) {
  bool queued = false;
  MachineHooks hooks;
  hooks.when_idle = [&](sender::MachineSession& session, sender::TimePoint now) {
    if (!queued) {
      queued = true;
      *mismatch = settings_list_mismatch(session.hello());
      if (!*mismatch) {
        for (uint8_t id = 0; id < session.hello()->settings_count; ++id) {
          session.enqueue(MachineOp::get_setting(id), now);
        }
        return;
      }
    }
    session.close(now);
  };
  return machine.run(hooks);
}

}  // namespace

int config_list_command(Machine& machine) {
  std::optional<std::string> mismatch;
  const MachineRun r = read_all_settings(machine, &mismatch);
  Reporter& out = machine.reporter();
  if (r.outcome.code != ExitCode::kDone) return finish_verb(out, "config", r.outcome, "");
  if (mismatch) {
    out.error(*mismatch);
    return to_int(ExitCode::kPortError);
  }
  const auto table = sender::settings_table();
  const char* origin = r.status ? settings_origin_name(r.status->settings_origin) : "unknown";
  const bool unsaved = r.status && (r.status->flags & kFlagSettingsUnsaved) != 0;
  if (out.options().json) {
    nlohmann::json list = nlohmann::json::array();
    for (const sender::SettingInfo& s : table) {
      list.push_back({{"id", s.id}, {"name", s.name}, {"value", r.settings[s.id].value_or(0)},
                      {"default", s.default_value}, {"min", s.min}, {"max", s.max},
                      {"meaning", s.meaning}});
    }
    out.event({{"event", "settings"}, {"origin", origin}, {"unsaved", unsaved}, {"settings", list}});
    return 0;
  }
  std::string text = format("controller settings (%s%s):\n", origin, unsaved ? ", changed and not saved" : "");
  for (const sender::SettingInfo& s : table) {
    const int32_t v = r.settings[s.id].value_or(0);
    text += format("  %-28s %8d  %-12s%s  %s\n", s.name, v, sender::range_text(s).c_str(),
                   v != s.default_value ? format(" (default %d)", s.default_value).c_str() : "",
                   s.meaning);
  }
  out.text(text);
  return 0;
}

namespace {

// SET_SETTING for each assignment, then (with `save`) SAVE_SETTINGS and its wait.
int write_settings(Machine& machine, const char* verb,
                   const std::vector<sender::SettingAssignment>& assignments, bool save,
                   const std::string& done_text) {
  std::optional<std::string> mismatch;
  bool queued = false;
  MachineHooks hooks;
  hooks.when_idle = [&](sender::MachineSession& session, sender::TimePoint now) {
    if (!queued) {
      queued = true;
      mismatch = settings_list_mismatch(session.hello());
      if (!mismatch) {
        for (const auto& a : assignments) session.enqueue(MachineOp::set_setting(a.id, a.value), now);
        if (save) {
          session.enqueue(MachineOp::save_settings(), now);
          session.enqueue(MachineOp::status(), now);
        }
        return;
      }
    }
    session.close(now);
  };
  const MachineRun r = machine.run(hooks);
  if (mismatch && r.outcome.code == ExitCode::kDone) {
    machine.reporter().error(*mismatch + "; nothing was written");
    return to_int(ExitCode::kPortError);
  }
  return finish_verb(machine.reporter(), verb, r.outcome, done_text);
}

}  // namespace

int config_set_command(Machine& machine, const std::string& name, const std::string& value, bool save) {
  const sender::SettingInfo* s = sender::find_setting(name);
  const int32_t v = *sender::parse_setting_value(*s, value, nullptr);
  return write_settings(machine, "config set", {{s->id, v, 0}}, save,
                        format("%s = %d%s", s->name, v,
                               save ? ", saved to the controller's EEPROM"
                                    : " (in use, not saved: it is lost at the next reset)"));
}

int config_save_command(Machine& machine, const std::string& file) {
  std::optional<std::string> mismatch;
  const MachineRun r = read_all_settings(machine, &mismatch);
  Reporter& out = machine.reporter();
  if (r.outcome.code != ExitCode::kDone) return finish_verb(out, "config save", r.outcome, "");
  if (mismatch) {
    out.error(*mismatch);
    return to_int(ExitCode::kPortError);
  }
  std::vector<int32_t> values;
  for (const auto& v : r.settings) values.push_back(v.value_or(0));
  const std::string origin =
      format("controller session 0x%08X, %s", r.hello ? r.hello->session_id : 0u,
             r.status ? settings_origin_name(r.status->settings_origin) : "unknown");
  try {
    write_file_atomically(file, sender::format_settings_file(values, origin));
  } catch (const std::exception& e) {
    out.error(format("config save: %s", e.what()));
    return to_int(ExitCode::kUsageOrBadFile);
  }
  return finish_verb(out, "config save", r.outcome,
                     format("%zu settings written to %s", values.size(), file.c_str()));
}

int config_load_command(Machine& machine, const std::string& file) {
  std::vector<sender::SettingAssignment> assignments;
  if (const int code = check_config_file(file, machine.reporter(), &assignments); code != 0) return code;
  return write_settings(machine, "config load", assignments, true,
                        format("%zu settings from %s set and saved to the controller's EEPROM",
                               assignments.size(), file.c_str()));
}

}  // namespace autoseal::sealsend
