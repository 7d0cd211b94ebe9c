// Runs one StreamSession over an open serial port with Boost.Asio: the port's descriptor for
// bytes, a steady timer for the session's deadlines, a signal set (Ctrl-C, SIGTERM, SIGHUP abort;
// SIGUSR1 pauses, SIGUSR2 resumes) and, on a terminal, single keys (p or space, r, q).
#ifndef AUTOSEAL_SEALSEND_JOB_RUNNER_H
#define AUTOSEAL_SEALSEND_JOB_RUNNER_H

#include <functional>

#include "autoseal/sender/session.h"
#include "reporter.h"
#include "serial_port.h"

namespace autoseal::sealsend {

struct RunnerOptions {
  bool keyboard = false;  // read single keys from the terminal on stdin
};

// Runs a session for `job` on `port` to its end, then calls `done` with it (for the summary).
void run_job(SerialPort& port, const sender::Job& job, const sender::SessionOptions& options,
             Reporter& reporter, const RunnerOptions& runner,
             const std::function<void(const sender::StreamSession&)>& done);

}  // namespace autoseal::sealsend

#endif  // AUTOSEAL_SEALSEND_JOB_RUNNER_H
