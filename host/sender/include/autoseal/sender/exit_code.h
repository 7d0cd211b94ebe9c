// The exit codes of sealsend, one per way a job can end; documented in `sealsend --help` and
// docs/sealsend.md. Stable: scripts depend on them.
#ifndef AUTOSEAL_SENDER_EXIT_CODE_H
#define AUTOSEAL_SENDER_EXIT_CODE_H

namespace autoseal::sender {

enum class ExitCode : int {
  kDone = 0,              // every code executed (done_index == end_index)
  kUsageOrBadFile = 2,    // bad option, unreadable or invalid codes file, file not for this machine
  kPortError = 3,         // port missing or unusable, nobody answered, not our protocol
  kControllerFault = 4,   // the controller latched a fault (named) or dropped the job
  kLinkLost = 5,          // no valid frame from the controller for the link timeout mid-job
  kControllerReset = 6,   // the controller rebooted mid-job (new session id)
  kAborted = 130,         // Ctrl-C / SIGTERM / 'q': ABORT sent and motors-off confirmed
};

constexpr int to_int(ExitCode code) { return static_cast<int>(code); }

// "done", "usage or bad file", ...: the short name used in logs and --json.
const char* exit_code_name(ExitCode code);

}  // namespace autoseal::sender

#endif  // AUTOSEAL_SENDER_EXIT_CODE_H
