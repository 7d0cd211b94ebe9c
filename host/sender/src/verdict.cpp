// How a job ended and what the user is told (verdict.h).
#include "autoseal/sender/verdict.h"

#include "autoseal/sender/text_format.h"

namespace autoseal::sender {

namespace {

const char* state_name(std::optional<ControllerState> state) {
  return state ? controller_state_name(*state) : "unknown";
}

}  // namespace

bool motors_off(ControllerState state) {
  return state == ControllerState::kIdle || state == ControllerState::kFault;
}

std::string Verdict::resume_hint(const JobTally& tally) {
  if (!tally.started) return "";
  return format("Put the robot back at the start of code %u and resume with --resume-from %u.",
                tally.done_index, tally.done_index);
}

Ending Verdict::job_over(const JobTally& tally, std::optional<ControllerState> state,
                         const std::optional<StatusMsg>& last_status) {
  if (tally.done_index >= tally.end_index) {
    outcome_.motors_off_confirmed = state && motors_off(*state);
    return {ExitCode::kDone, format("job done: codes %u..%u executed (%u codes)", tally.first_index,
                                    tally.end_index - 1, tally.end_index - tally.first_index)};
  }
  if (state == ControllerState::kFault) {
    const bool said = last_status && last_status->state == ControllerState::kFault;
    return fault(said ? last_status->fault : FaultCode::kNone,
                 said ? last_status->internal_fault : InternalFault::kNone, "", tally,
                 said ? last_status->fault_detail : 0);
  }
  if (last_status && last_status->job_end == JobEnd::kOperatorAbort &&
      state == ControllerState::kIdle) {
    outcome_.motors_off_confirmed = true;
    outcome_.operator_abort = true;
    return {ExitCode::kAborted,
            format("aborted with the board's abort button after the codes below %u of %u were "
                   "executed; motors off confirmed (controller IDLE). %s",
                   tally.done_index, tally.end_index, resume_hint(tally).c_str())};
  }
  outcome_.motors_off_confirmed = state && motors_off(*state);
  return {ExitCode::kControllerFault,
          format("the controller left the job without a fault (state %s) after executing the "
                 "codes below %u of %u. %s",
                 state_name(state), tally.done_index, tally.end_index, resume_hint(tally).c_str())};
}

Ending Verdict::fault(FaultCode fault_code, InternalFault internal, const std::string& context,
                      const JobTally& tally, uint8_t detail) {
  outcome_.fault = fault_code;
  outcome_.internal_fault = internal;
  outcome_.fault_detail = detail;
  outcome_.motors_off_confirmed = true;
  return {ExitCode::kControllerFault,
          format("controller FAULT: %s%s; its motors are off and the fault is latched. Codes "
                 "below %u executed. Remove the cause, then continue with --clear-fault. %s",
                 fault_description(fault_code, internal, detail), context.c_str(), tally.done_index,
                 resume_hint(tally).c_str())};
}

Ending Verdict::controller_reset(JobTally& tally, uint32_t new_session, const std::string& how,
                                 std::optional<uint32_t> exact_done) {
  outcome_.new_session_id = new_session;
  outcome_.motors_off_confirmed = false;
  std::string text = format(
      "the controller reset during the job (%s): it lost its queue and its position, its motors "
      "are off. ",
      how.c_str());
  if (exact_done && *exact_done >= tally.done_index && *exact_done <= tally.end_index) {
    tally.done_index = *exact_done;
    outcome_.done_index_exact = true;
    text += format("Its restart report says codes below %u were executed. ", tally.done_index);
  } else if (tally.acked_index > tally.done_index) {
    text += format("Codes below %u are known executed; codes %u..%u had reached it and may "
                   "have run before the reset. ",
                   tally.done_index, tally.done_index, tally.acked_index - 1);
  } else {
    text += format("Codes below %u are known executed. ", tally.done_index);
  }
  return {ExitCode::kControllerReset, text + resume_hint(tally)};
}

Ending Verdict::port_failed(const std::string& reason, const JobTally& tally, bool aborting) const {
  return {aborting && abort_code_ != ExitCode::kAborted ? abort_code_ : ExitCode::kLinkLost,
          format("the port failed during the job (%s) after the codes below %u executed; the "
                 "controller's link watchdog stops the motors by itself. %s",
                 reason.c_str(), tally.done_index, resume_hint(tally).c_str())};
}

Ending Verdict::fault_before_job(FaultCode fault_code, InternalFault internal, uint8_t detail) {
  outcome_.fault = fault_code;
  outcome_.internal_fault = internal;
  outcome_.fault_detail = detail;
  outcome_.motors_off_confirmed = true;
  return {ExitCode::kControllerFault,
          format("the controller is in FAULT (%s) before the job started; its motors are "
                 "off. Nothing was sent. Remove the cause, then run again with --clear-fault.",
                 fault_description(fault_code, internal, detail))};
}

Ending Verdict::start_refused(NakReason reason, const std::string& text) {
  outcome_.refusal = reason;
  outcome_.motors_off_confirmed = true;  // START is accepted in IDLE only
  return {ExitCode::kControllerFault, text + ". Nothing was executed."};
}

Ending Verdict::stopped_before_job(ExitCode code, const std::string& message,
                                   std::optional<ControllerState> state) {
  outcome_.motors_off_confirmed = state && motors_off(*state);
  return {code, message + " (before any job started)"};
}

void Verdict::begin_abort(ExitCode code, const std::string& message) {
  abort_code_ = code;
  abort_message_ = message;
}

Ending Verdict::abort_confirmed(ControllerState state, std::optional<FaultCode> fault) {
  outcome_.motors_off_confirmed = true;
  if (fault) outcome_.fault = fault;
  return {abort_code_, abort_message_ + format("; motors off confirmed (controller %s)",
                                               controller_state_name(state))};
}

Ending Verdict::abort_unconfirmed() const {
  return {abort_code_ == ExitCode::kAborted ? ExitCode::kLinkLost : abort_code_,
          abort_message_ +
              "; ABORT was NOT confirmed: the controller's link watchdog stops the motors by "
              "itself within a second, but check the robot and use the e-stop if it moves"};
}

Ending Verdict::interrupt_gave_up() const {
  return {ExitCode::kAborted,
          abort_message_ + "; gave up waiting after a second interrupt: motors off NOT "
                           "confirmed, check the robot and use the e-stop if it moves"};
}

void Verdict::close(const Ending& ending, const JobTally& tally) {
  outcome_.code = ending.code;
  outcome_.message = ending.message;
  outcome_.done_index = tally.done_index;
  outcome_.acked_index = tally.acked_index;
  outcome_.job_started = tally.started;
}

}  // namespace autoseal::sender
