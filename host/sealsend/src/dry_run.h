// `sealsend --dry-run`: check the codes file and show what would be sent, without a port.
#ifndef AUTOSEAL_SEALSEND_DRY_RUN_H
#define AUTOSEAL_SEALSEND_DRY_RUN_H

#include <cstdint>
#include <string>

#include "autoseal/codes_file.h"

namespace autoseal::sealsend {

struct DryRunOptions {
  uint32_t first_index = 0;
  bool json = false;
  bool verbose = false;  // every CODES frame in hex
};

// Prints the plan on stdout; returns the exit code (0).
int dry_run(const std::string& file_name, const CodesFile& file, const DryRunOptions& options);

}  // namespace autoseal::sealsend

#endif  // AUTOSEAL_SEALSEND_DRY_RUN_H
