// sealcal's subcommands: each adds itself to the app and runs when chosen. A subcommand's run
// function returns the program's exit code (exit_codes below).
#ifndef AUTOSEAL_SEALCAL_COMMANDS_H
#define AUTOSEAL_SEALCAL_COMMANDS_H

#include <functional>

#include <CLI/CLI.hpp>

namespace autoseal::sealcal {

enum ExitCode : int {
  kOk = 0,
  kInternal = 1,
  kUsage = 2,
  kUnreadableInput = 3,
  kCalibrationRefused = 4,  // too few usable views, an RMS over the limit, mixed photo sizes
  kCannotWrite = 7,
  kMachine = 5,             // teach: the controller (port, no answer, a fault, a lost link, not homed)
  kRegistrationFailed = 8,  // the mat's markers not found, or a pose fit worse than its limit
  kBadCalibrationFile = 9,  // camera.yml or machine.yml missing or corrupt
  kTeachRefused = 10,       // teach: the fit refused (a residual over 0.5 mm, the scale off 1, too few points)
  kAborted = 130,           // teach: left with q or Ctrl-C before the fit
};

// Adds a subcommand to `app`; `run` is set to its action when the user picks it.
using Command = std::function<int()>;
using AddCommand = void (*)(CLI::App& app, Command& run);

void add_mat_command(CLI::App& app, Command& run);    // mat_command.cpp
void add_board_command(CLI::App& app, Command& run);  // board_command.cpp
void add_camera_command(CLI::App& app, Command& run);  // camera_command.cpp
void add_check_command(CLI::App& app, Command& run);   // check_command.cpp
void add_teach_command(CLI::App& app, Command& run);  // teach_command.cpp

}  // namespace autoseal::sealcal

#endif  // AUTOSEAL_SEALCAL_COMMANDS_H
