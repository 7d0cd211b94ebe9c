// The handshake from opening the port to the running job (handshake.h).
#include "autoseal/sender/handshake.h"

#include <algorithm>
#include <cmath>

#include "autoseal/sender/machine_session.h"
#include "autoseal/sender/text_format.h"

namespace autoseal::sender {

namespace {

using Kind = HandshakeStep::Kind;

HandshakeStep ended(ExitCode code, std::string message) {
  HandshakeStep step;
  step.kind = Kind::kEnded;
  step.ending = Ending{code, std::move(message)};
  return step;
}

HandshakeStep started(uint32_t next_index, uint32_t credit, bool held) {
  HandshakeStep step;
  step.kind = Kind::kStarted;
  step.next_index = next_index;
  step.credit = credit;
  step.held = held;
  return step;
}

HandshakeStep of_kind(Kind kind) {
  HandshakeStep step;
  step.kind = kind;
  return step;
}

}  // namespace

Handshake::Handshake(const Job& job, const SessionOptions& options, Phase& phase, Link& link,
                     CommandChannel& commands, Verdict& verdict, SessionObserver& observer)
    : job_(job),
      options_(options),
      end_(static_cast<uint32_t>(job.codes.size())),
      phase_(phase),
      link_(link),
      commands_(commands),
      verdict_(verdict),
      observer_(observer),
      clear_fault_(options.clear_fault) {}

void Handshake::begin(TimePoint now) {
  phase_ = Phase::kConnecting;
  wait_.begin(now, options_.timing.connect_probe_after, options_.timing.connect_probe_interval,
              options_.timing.connect_timeout);
}

HandshakeStep Handshake::service(TimePoint now) {
  if (phase_ != Phase::kConnecting) return {};
  if (wait_.serve(now, link_)) return ended(ExitCode::kPortError, wait_.give_up_message());
  return {};
}

TimePoint Handshake::next_deadline() const {
  if (phase_ != Phase::kConnecting) return TimePoint::max();
  return wait_.next_deadline();
}

HandshakeStep Handshake::on_hello(const HelloMsg& hello, TimePoint now) {
  const bool again = session_id_ != 0;
  session_id_ = hello.session_id;
  hello_ = hello;
  observer_.on_hello(hello);
  if (again) {
    notice(Severity::kWarning, "reset",
           format("the controller restarted before the job began (new session 0x%08X, %s); "
                  "starting the handshake again",
                  hello.session_id, reset_cause_name(hello.reset_cause)));
  }
  if (hello.protocol_version != kProtocolVersion) {
    return ended(ExitCode::kPortError,
                 format("the controller speaks protocol version %u, this sealsend speaks version %u; "
                        "update the firmware or sealsend so they match. Nothing was sent.",
                        hello.protocol_version, kProtocolVersion));
  }
  const double controller_mm = hello.step_um / 1000.0;
  if (job_.step_mm) {
    const double file_um = *job_.step_mm * 1000.0;
    if (std::fabs(file_um - hello.step_um) > options_.step_tolerance_um) {
      return ended(
          ExitCode::kUsageOrBadFile,
          format("step geometry mismatch: the codes file was made for %.4g mm per code "
                 "(header step_mm) but this controller moves %.4g mm per code (HELLO step_um "
                 "%u); every move would be %+.1f%% off. Nothing was sent. Regenerate the codes "
                 "with a %.4g mm step, or connect the machine the file was made for.",
                 *job_.step_mm, controller_mm, hello.step_um,
                 (controller_mm / *job_.step_mm - 1.0) * 100.0, controller_mm));
    }
  } else {
    notice(Severity::kWarning, "geometry",
           format("the codes file has no step_mm header (bare form): assuming it was made for "
                  "this controller's %.4g mm step",
                  controller_mm));
  }
  query(now);
  return of_kind(Kind::kConnected);
}

void Handshake::query(TimePoint now) {
  phase_ = Phase::kQuerying;
  commands_.issue(GetStatusMsg{}, now, options_.timing.prejob_command_timeout);
}

void Handshake::send_start(TimePoint now) {
  phase_ = Phase::kStarting;
  start_sent_ = true;
  commands_.issue(start_message(), now, options_.timing.prejob_command_timeout);
}

// The job the controller holds is the one our START asked for, and nothing of it has been queued
// or executed: taking it over is the same as starting it again.
bool Handshake::holds_our_job_untouched(const StatusMsg& status) const {
  return (status.state == ControllerState::kRunning || status.state == ControllerState::kStopping ||
          status.state == ControllerState::kHold) &&
         status.end_index == end_ && status.next_index == job_.first_index &&
         status.done_index == job_.first_index && status.queue_used == 0;
}

HandshakeStep Handshake::on_status(const StatusMsg& status, TimePoint now) {
  if (status.state == ControllerState::kFault) {
    if (clear_fault_) {
      clear_fault_ = false;
      notice(Severity::kWarning, "clear_fault",
             format("the controller is in FAULT (%s); sending CLEAR_FAULT as asked",
                    fault_description(status.fault, status.internal_fault, status.fault_detail)));
      phase_ = Phase::kClearing;
      commands_.issue(ClearFaultMsg{}, now, options_.timing.prejob_command_timeout);
      return {};
    }
    HandshakeStep step;
    step.kind = Kind::kEnded;
    step.ending = verdict_.fault_before_job(status.fault, status.internal_fault, status.fault_detail);
    return step;
  }
  if (status.state == ControllerState::kIdle) {
    send_start(now);
    return {};
  }
  if (start_sent_ && holds_our_job_untouched(status)) {
    notice(Severity::kWarning, "start_held",
           "the controller started the job, but its link watchdog held it before the "
           "answer to START reached us; nothing was executed: resuming it");
    // The queue is empty: the whole queue is the credit.
    return started(status.next_index, hello_ ? hello_->queue_capacity : 0u,
                   status.state != ControllerState::kRunning);
  }
  if (!options_.abort_stale_job) {
    return ended(ExitCode::kPortError,
                 format("the controller is busy with another job (state %s, done %u of %u)",
                        controller_state_name(status.state), status.done_index, status.end_index));
  }
  notice(Severity::kWarning, "stale_job",
         format("the controller still held a job from an earlier run (state %s, codes below "
                "%u of %u executed); sending ABORT before the new START",
                controller_state_name(status.state), status.done_index, status.end_index));
  phase_ = Phase::kClearing;
  commands_.issue(AbortMsg{}, now, options_.timing.prejob_command_timeout);
  return {};
}

HandshakeStep Handshake::on_start_acked(const AckMsg& ack, TimePoint now) {
  if (ack.next_index == job_.first_index && ack.done_index == job_.first_index) {
    if (ack.state == ControllerState::kRunning) return started(ack.next_index, ack.credit, false);
    if (ack.state == ControllerState::kHold || ack.state == ControllerState::kStopping) {
      // A repeat of our START, answered after the controller's watchdog held a job: ours if
      // its first START's answer was lost. STATUS (with end_index) tells.
      query(now);
      return {};
    }
  }
  return of_kind(Kind::kReissue);
}

HandshakeStep Handshake::on_stale_job_aborted(const AckMsg& ack, TimePoint now) {
  if (ack.state == ControllerState::kFault) {
    query(now);
  } else {
    send_start(now);
  }
  return {};
}

HandshakeStep Handshake::on_clear_fault_acked(const AckMsg& ack, TimePoint now) {
  if (ack.state == ControllerState::kIdle) {
    notice(Severity::kInfo, "clear_fault", "fault cleared; the controller is idle");
    send_start(now);
  } else {
    query(now);
  }
  return {};
}

HandshakeStep Handshake::on_refused(MessageType type, const NakMsg& nak, TimePoint now) {
  if (type == MessageType::kStart &&
      (nak.reason == NakReason::kNotHomed || nak.reason == NakReason::kNotAtStart ||
       nak.reason == NakReason::kOutsideTravel)) {
    HandshakeStep step;
    step.kind = Kind::kEnded;
    std::optional<MachineGeometry> geometry;
    if (hello_) geometry = MachineGeometry::of(*hello_);
    step.ending = verdict_.start_refused(nak.reason,
                                         refusal_text(type, nak.reason, std::nullopt, geometry));
    return step;
  }
  if (nak.reason != NakReason::kBadState) return of_kind(Kind::kNotMine);
  if (type == MessageType::kStart && ++start_refusals_ <= 2) {
    notice(Severity::kWarning, "start_refused",
           "the controller refused START (not idle); asking for its state again");
    start_sent_ = false;
    query(now);
    return {};
  }
  if (type == MessageType::kClearFault) {
    return ended(ExitCode::kControllerFault,
                 "the controller refused CLEAR_FAULT: the fault's cause (e.g. the e-stop) is still "
                 "active; its motors are off. Remove the cause and run again.");
  }
  return of_kind(Kind::kNotMine);
}

HandshakeStep Handshake::on_gave_up(const char* name) const {
  return ended(ExitCode::kPortError,
               format("the controller stopped answering (%s unanswered) before the job started; "
                      "nothing was executed",
                      name));
}

void Handshake::notice(Severity severity, const char* kind, const std::string& text) {
  observer_.on_notice(severity, kind, text);
}

}  // namespace autoseal::sender
