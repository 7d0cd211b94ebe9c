// The machine work around a job (the homed check, the start on the lattice, the travel check of
// the whole path, the travel to the start, the park move after it), each through one
// MachineSession on the port (machine_commands.h's Machine).
#ifndef AUTOSEAL_SEALSEND_JOB_SETUP_H
#define AUTOSEAL_SEALSEND_JOB_SETUP_H

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "autoseal/codes_file.h"
#include "autoseal/sender/machine_frame.h"
#include "autoseal/sender/session_types.h"
#include "machine_commands.h"

namespace autoseal::sealsend {

// Where a job starts, as the user asked for it.
struct JobStartRequest {
  std::optional<sender::MachineMm> start;  // --start, or the header's start_machine_mm
  bool from_header = false;
  bool here = false;                       // --here
  bool home_first = false;                 // --home
  std::optional<sender::MachineMm> park;   // --park
};

// The job's machine work before START: connect, check the step, the start (on the lattice, said
// when rounding moved it), the whole path inside the travel (exit 2 naming the first index that
// leaves it), homed (or home with --home), then the travel move to where code first_index starts.
// On success fills job->start_x_steps/start_y_steps and returns 0; else the exit code. With
// `controller_settings`, also reads every setting of the controller into it (by id; empty when
// the controller's list differs from this sealsend's), for the job log's prediction.
int prepare_job(Machine& machine, const std::string& file_name, const CodesFile& file,
                const JobStartRequest& request, sender::Job* job,
                std::vector<std::optional<int32_t>>* controller_settings = nullptr);
// The park move after a job that ended done.
int park_after_job(Machine& machine, sender::MachineMm park);

}  // namespace autoseal::sealsend

#endif  // AUTOSEAL_SEALSEND_JOB_SETUP_H
