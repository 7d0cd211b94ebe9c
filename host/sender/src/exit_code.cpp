#include "autoseal/sender/exit_code.h"

namespace autoseal::sender {

const char* exit_code_name(ExitCode code) {
  switch (code) {
    case ExitCode::kDone: return "done";
    case ExitCode::kUsageOrBadFile: return "usage or bad file";
    case ExitCode::kPortError: return "port error";
    case ExitCode::kControllerFault: return "controller fault";
    case ExitCode::kLinkLost: return "link lost";
    case ExitCode::kControllerReset: return "controller reset";
    case ExitCode::kAborted: return "aborted by user";
  }
  return "unknown";
}

}  // namespace autoseal::sender
