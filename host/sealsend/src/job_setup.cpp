// The machine work around a job (job_setup.h).
#include "job_setup.h"

#include <cmath>
#include <string>

#include "autoseal/sender/text_format.h"

namespace autoseal::sealsend {

using sender::ExitCode;
using sender::format;
using sender::MachineGeometry;
using sender::MachineMm;
using sender::MachineOp;
using sender::to_int;

int prepare_job(Machine& machine, const std::string& file_name, const CodesFile& file,
                const JobStartRequest& request, sender::Job* job,
                std::vector<std::optional<int32_t>>* controller_settings) {
  Reporter& out = machine.reporter();
  enum class Stage { kCheck, kHomed, kTravelled, kDone } stage = Stage::kCheck;
  bool settings_asked = controller_settings == nullptr;
  bool aborted_stale = false;  // a job an earlier run left was aborted once
  std::optional<LocalEnding> local;
  sender::LatticePoint start{};  // where code 0 starts (--start, header) or code first (--here)
  sender::LatticePoint first_point{};  // where code first_index starts
  auto stop = [&](sender::MachineSession& session, sender::TimePoint now, int code, std::string message) {
    local = LocalEnding{code, std::move(message)};
    stage = Stage::kDone;
    session.close(now);
  };
  // The start (known now, or the carriage's position for --here), then the whole path checked.
  auto plan_start = [&](sender::MachineSession& session, sender::TimePoint now) -> bool {
    const MachineGeometry g = *session.geometry();
    uint32_t check_from = 0;
    if (request.here) {
      const StatusMsg& s = *session.last_status();
      const sender::LatticeStart here = sender::round_to_lattice(
          g, {g.mm_of_counts(s.machine_x_counts), g.mm_of_counts(s.machine_y_counts)});
      start = here.steps;
      first_point = start;
      check_from = job->first_index;
      out.info(format("--here: the job starts at the lattice point nearest the carriage, %s",
                      sender::mm_text(here.mm).c_str()));
    } else {
      const sender::LatticeStart s = sender::round_to_lattice(g, *request.start);
      if (s.moved) {
        out.info(format("the start %s is not on the machine's %.4g mm lattice from machine zero: "
                        "rounded to %s",
                        sender::mm_text(s.requested).c_str(), g.step_mm(), sender::mm_text(s.mm).c_str()));
      }
      start = s.steps;
      first_point = sender::position_before(file.codes, 0, job->first_index, start);
    }
    if (const auto exit = sender::first_exit_from_travel(g, file.codes, check_from, start)) {
      stop(session, now, to_int(ExitCode::kUsageOrBadFile),
           exit->at_start
               ? format("%s: the start %s is outside the travel %s; nothing moved",
                        file_name.c_str(), sender::mm_text(exit->target_mm).c_str(), g.travel_text().c_str())
               : format("%s: the path leaves the travel %s at code index %u, which goes to %s; "
                        "nothing moved",
                        file_name.c_str(), g.travel_text().c_str(), exit->index,
                        sender::mm_text(exit->target_mm).c_str()));
      return false;
    }
    return true;
  };
  auto not_homed = [&](sender::MachineSession& session, sender::TimePoint now) {
    stop(session, now, to_int(ExitCode::kControllerFault),
         format("the controller is not homed (machine zero unknown), so the job cannot start: "
                "home it first with `sealsend --port %s home`, or add --home to this command; "
                "nothing moved",
                machine.options().port.c_str()));
  };
  MachineHooks hooks;
  hooks.when_idle = [&](sender::MachineSession& session, sender::TimePoint now) {
    switch (stage) {
      case Stage::kCheck: {
        if (!settings_asked) {
          settings_asked = true;
          if (!settings_list_mismatch(session.hello())) {
            for (uint8_t id = 0; id < session.hello()->settings_count; ++id) {
              session.enqueue(MachineOp::get_setting(id), now);
            }
            return;
          }
        }
        const HelloMsg& hello = *session.hello();
        const MachineGeometry g = MachineGeometry::of(hello);
        if (file.step_mm && std::fabs(*file.step_mm * 1000.0 - hello.step_um) > 0.5) {
          stop(session, now, to_int(ExitCode::kUsageOrBadFile),
               format("step geometry mismatch: %s was made for %.4g mm per code (header step_mm) "
                      "but this controller moves %.4g mm per code. Nothing was sent, nothing moved. Regenerate the "
                      "codes with a %.4g mm step, or connect the machine the file was made for.",
                      file_name.c_str(), *file.step_mm, g.step_mm(), g.step_mm()));
          return;
        }
        const StatusMsg& status = *session.last_status();
        if (status.state == ControllerState::kRunning || status.state == ControllerState::kStopping ||
            status.state == ControllerState::kHold) {
          if (aborted_stale) {
            stop(session, now, to_int(ExitCode::kControllerFault),
                 format("the controller still holds a job (state %s) after ABORT",
                        controller_state_name(status.state)));
            return;
          }
          aborted_stale = true;
          out.info(format("the controller still held a job from an earlier run (state %s, codes "
                          "below %u of %u executed); sending ABORT first",
                          controller_state_name(status.state), status.done_index, status.end_index));
          session.enqueue(MachineOp::abort_job(), now);
          session.enqueue(MachineOp::status(), now);
          return;
        }
        if (status.state == ControllerState::kFault) {
          stop(session, now, to_int(ExitCode::kControllerFault),
               format("the controller is in FAULT (%s); its motors are off. Nothing moved. Remove "
                      "the cause, then run again with --clear-fault",
                      fault_description(status.fault, status.internal_fault, status.fault_detail)));
          return;
        }
        const bool homed = (status.flags & kFlagHomed) != 0;
        if (!request.here && !plan_start(session, now)) return;
        if (!homed) {
          if (!request.home_first) {
            not_homed(session, now);
            return;
          }
          out.info("not homed: homing first (--home)");
          session.enqueue(MachineOp::home(), now);
          session.enqueue(MachineOp::status(), now);
          stage = Stage::kHomed;
          return;
        }
        stage = Stage::kHomed;
        [[fallthrough]];
      }
      case Stage::kHomed: {
        if ((session.last_status()->flags & kFlagHomed) == 0) {
          not_homed(session, now);
          return;
        }
        if (request.here && !plan_start(session, now)) return;
        const MachineGeometry g = *session.geometry();
        const int32_t x = first_point.x * g.counts_per_step;
        const int32_t y = first_point.y * g.counts_per_step;
        out.info(format("travelling to the start of code %u at %s (valve closed, nozzle up)",
                        job->first_index,
                        sender::mm_text({g.mm_of_steps(first_point.x), g.mm_of_steps(first_point.y)}).c_str()));
        session.enqueue(MachineOp::move_to(x, y), now);
        stage = Stage::kTravelled;
        return;
      }
      case Stage::kTravelled:
        stage = Stage::kDone;
        session.close(now);
        return;
      case Stage::kDone:
        session.close(now);
        return;
    }
  };
  const MachineRun r = machine.run(hooks);
  if (controller_settings != nullptr && !settings_list_mismatch(r.hello)) *controller_settings = r.settings;
  if (r.outcome.code != ExitCode::kDone) return finish_verb(out, "job", r.outcome, "");
  if (local) {
    out.error(local->message);
    out.event({{"event", "result"}, {"verb", "job"}, {"exit_code", local->code}, {"message", local->message}});
    return local->code;
  }
  job->start_x_steps = first_point.x;
  job->start_y_steps = first_point.y;
  return 0;
}

int park_after_job(Machine& machine, MachineMm park) {
  Reporter& out = machine.reporter();
  const TravelRun travel = travel_to(machine, park, "--park", "not parked", "parking at", false);
  if (travel.refused) {
    out.error(travel.refused->message);
    return travel.refused->code;
  }
  return finish_verb(out, "park", travel.run.outcome, "parked at " + sender::mm_text(park));
}

}  // namespace autoseal::sealsend
