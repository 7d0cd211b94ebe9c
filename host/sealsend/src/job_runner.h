// Runs the sender's sessions over an open serial port with Boost.Asio: the port's descriptor for
// bytes, a steady timer for the session's deadlines, a signal set (Ctrl-C, SIGTERM, SIGHUP abort;
// SIGUSR1 pauses, SIGUSR2 resumes a job) and, on a terminal, single keys. A job (StreamSession)
// takes p or space, r, q; a machine session (MachineSession: home, goto, jog, config) gets the
// keys through a hook and is handed back whenever it is idle, so the caller queues what follows.
#ifndef AUTOSEAL_SEALSEND_JOB_RUNNER_H
#define AUTOSEAL_SEALSEND_JOB_RUNNER_H

#include <functional>
#include <string_view>

#include "autoseal/sender/machine_session.h"
#include "autoseal/sender/session.h"
#include "reporter.h"
#include "serial_port.h"

namespace autoseal::sealsend {

struct RunnerOptions {
  bool keyboard = false;  // read single keys from the terminal on stdin
  // Also told everything a job's session reports, after the reporter (the job log's trace).
  sender::SessionObserver* job_watcher = nullptr;
};

// Runs a session for `job` on `port` to its end, then calls `done` with it (for the summary).
void run_job(SerialPort& port, const sender::Job& job, const sender::SessionOptions& options,
             Reporter& reporter, const RunnerOptions& runner,
             const std::function<void(const sender::StreamSession&)>& done);

struct MachineHooks {
  // Called whenever the session is idle (connected, nothing queued or running): queue the next
  // operation, or close() it.
  std::function<void(sender::MachineSession&, sender::TimePoint)> when_idle;
  // Raw bytes typed on the terminal (only with RunnerOptions::keyboard); arrow keys arrive as
  // escape sequences. Ctrl-C stays a signal.
  std::function<void(sender::MachineSession&, std::string_view, sender::TimePoint)> on_keys;
  // After every event (bytes, timer, key): e.g. to redraw a live position.
  std::function<void(const sender::MachineSession&)> after_event;
};

// Runs a machine session on `port` to its end; `observer` gets its reports. Returns the outcome
// and leaves what the session learnt in *hello, *status and *next_seq.
struct MachineRun {
  sender::MachineOutcome outcome;
  std::optional<HelloMsg> hello;
  std::optional<StatusMsg> status;
  std::vector<std::optional<int32_t>> settings;  // by id, as SETTING answered
  uint8_t next_seq = 0;
};
MachineRun run_machine(SerialPort& port, const sender::MachineOptions& options,
                       sender::SessionObserver& observer, Reporter& reporter,
                       const RunnerOptions& runner, const MachineHooks& hooks);

}  // namespace autoseal::sealsend

#endif  // AUTOSEAL_SEALSEND_JOB_RUNNER_H
