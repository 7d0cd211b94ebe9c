// The verdict: how a job ended and what the user is told. From the job's indices (JobTally), the
// controller's last word and the reason the session stops, it picks the exit code (done, fault,
// link lost, controller reset, aborted, port error), writes the message with the resume hint
// (--resume-from the first code not known executed; after a reset the index the rebooted
// controller reported, when it did) and fills the Outcome. It is not the decision to stop: the
// session, the handshake and the channel decide when; the verdict says what it came to.
#ifndef AUTOSEAL_SENDER_VERDICT_H
#define AUTOSEAL_SENDER_VERDICT_H

#include <cstdint>
#include <optional>
#include <string>

#include "autoseal/messages.h"
#include "autoseal/sender/session_types.h"

namespace autoseal::sender {

// How far the job got, as the code stream knows it.
struct JobTally {
  uint32_t first_index = 0;
  uint32_t end_index = 0;
  uint32_t done_index = 0;   // every code below it executed
  uint32_t acked_index = 0;  // every code below it reached the controller
  bool started = false;      // START was acknowledged
};

// An exit code with its message.
struct Ending {
  ExitCode code = ExitCode::kDone;
  std::string message;
};

bool motors_off(ControllerState state);

class Verdict {
 public:
  // "Put the robot back at the start of code N and resume with --resume-from N." once the job
  // started; empty before.
  static std::string resume_hint(const JobTally& tally);

  // The job looks over (every code done, or the controller idle or in FAULT, or no final STATUS):
  // done, the controller's fault, the board's abort button (exit 130), or a job left without a
  // fault.
  Ending job_over(const JobTally& tally, std::optional<ControllerState> state,
                  const std::optional<StatusMsg>& last_status);
  // The controller is in FAULT during the job: its motors are off, the fault latched.
  Ending fault(FaultCode fault, InternalFault internal, const std::string& context,
               const JobTally& tally, uint8_t detail = 0);
  // A frame from another session arrived during the job. `exact_done`, the old session's done
  // index from the rebooted controller's HELLO, is taken when it is plausible; then
  // tally.done_index becomes it.
  Ending controller_reset(JobTally& tally, uint32_t new_session, const std::string& how,
                          std::optional<uint32_t> exact_done);
  // The port failed (unplugged adapter, closed pty) after START went out; `aborting`: while an
  // ABORT waited for its answer.
  Ending port_failed(const std::string& reason, const JobTally& tally, bool aborting) const;
  // The controller is in FAULT when the handshake asks; nothing was sent.
  Ending fault_before_job(FaultCode fault, InternalFault internal, uint8_t detail = 0);
  // START refused for a reason of the machine (not homed, not at the start, outside the travel).
  Ending start_refused(NakReason reason, const std::string& text);
  // A reason to stop before any START went out: nothing to abort.
  Ending stopped_before_job(ExitCode code, const std::string& message,
                            std::optional<ControllerState> state);

  // An ABORT is on its way for `code`/`message`; the ABORT's end says the rest.
  void begin_abort(ExitCode code, const std::string& message);
  ExitCode abort_code() const { return abort_code_; }
  // The controller's motors are off (ACK of ABORT, or a STATUS) in `state`.
  Ending abort_confirmed(ControllerState state, std::optional<FaultCode> fault);
  // ABORT was never answered within its window.
  Ending abort_unconfirmed() const;
  // The user interrupted again while their own abort waited for its answer: stop waiting.
  Ending interrupt_gave_up() const;

  void note_started() { outcome_.job_started = true; }
  // Writes the ending and the tally into the outcome.
  void close(const Ending& ending, const JobTally& tally);
  const Outcome& outcome() const { return outcome_; }

 private:
  Outcome outcome_;
  ExitCode abort_code_ = ExitCode::kAborted;
  std::string abort_message_;
};

}  // namespace autoseal::sender

#endif  // AUTOSEAL_SENDER_VERDICT_H
