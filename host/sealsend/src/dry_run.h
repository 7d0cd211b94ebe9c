// `sealsend --dry-run`: check the codes file and show what would be sent, without a port.
#ifndef AUTOSEAL_SEALSEND_DRY_RUN_H
#define AUTOSEAL_SEALSEND_DRY_RUN_H

#include <cstdint>
#include <string>

#include <optional>

#include "autoseal/codes_file.h"
#include "autoseal/core/controller_config.h"
#include "autoseal/sender/machine_frame.h"

namespace autoseal::sealsend {

struct DryRunOptions {
  uint32_t first_index = 0;
  bool json = false;
  bool verbose = false;  // every CODES frame in hex
  std::optional<sender::MachineMm> start;  // where code 0 starts; nullopt: --here
  const char* start_source = "";           // "--start", "the header's start_machine_mm", "--here"
  core::ControllerConfig settings;         // the prediction's: --settings FILE, or the defaults
  std::string settings_source = "the default settings";
};

// Prints the plan on stdout: the travel (the parameter list's defaults: no controller is asked),
// the start on the lattice, the travel to it, the path's extent in machine mm, the frames, and
// the job's predicted time and bead (job_prediction.h) with `settings`. Returns
// 0, or 2 when the path leaves the default travel (first index and where printed on stderr).
int dry_run(const std::string& file_name, const CodesFile& file, const DryRunOptions& options);

}  // namespace autoseal::sealsend

#endif  // AUTOSEAL_SEALSEND_DRY_RUN_H
