// Opening the controller's port for a machine verb, as sealsend and `sealcal teach` both do: the
// device or `auto`, the reporter's options, and one Machine on the open port for the verb's run.
#ifndef AUTOSEAL_SEALSEND_MACHINE_OPEN_H
#define AUTOSEAL_SEALSEND_MACHINE_OPEN_H

#include <functional>
#include <optional>
#include <string>

#include "machine_commands.h"
#include "reporter.h"
#include "serial_port.h"

namespace autoseal::sealsend {

// Opens the port (a device or `auto`) into `port`; false with the error reported and the exit
// code (3, or 2 without --port) in *code.
bool open_port(const CommonOptions& common, Reporter& reporter, std::optional<SerialPort>& port,
               std::string* name, int* code);

// What the reporter shows: --json, -v, a live line when stdout is a terminal; a machine verb
// shows the controller's HELLO only with -v.
ReporterOptions reporter_options(const CommonOptions& common, bool machine_verb);

// A machine verb: opens the port, runs `verb` on it, closes it, waits for the output to be taken;
// returns the verb's exit code (or the port's). `program` prefixes the reporter's lines.
int with_machine(const CommonOptions& common, const std::function<int(Machine&)>& verb,
                 const std::string& program = "sealsend");

}  // namespace autoseal::sealsend

#endif  // AUTOSEAL_SEALSEND_MACHINE_OPEN_H
