// Opening the controller's port for a machine verb (machine_open.h).
#include "machine_open.h"

#include <unistd.h>

#include <random>

#include "autoseal/sender/exit_code.h"

namespace autoseal::sealsend {

using sender::ExitCode;
using sender::to_int;

bool open_port(const CommonOptions& common, Reporter& reporter, std::optional<SerialPort>& port,
               std::string* name, int* code) {
  if (common.port.empty()) {
    reporter.error("--port is required (a device, or auto; --list shows the ports; --dry-run needs none)");
    *code = to_int(ExitCode::kUsageOrBadFile);
    return false;
  }
  *name = common.port;
  try {
    if (*name == "auto") {
      *name = find_controller_port();
      reporter.info("--port auto: using " + *name);
    }
    port.emplace(*name, common.baud);
  } catch (const PortError& e) {
    reporter.error(e.what());
    *code = to_int(ExitCode::kPortError);
    return false;
  }
  if (common.verbose) {
    reporter.info("opened " + *name + " at " + std::to_string(common.baud) + " baud 8N1 (" +
                  port->configured_by() + ")");
  }
  return true;
}

ReporterOptions reporter_options(const CommonOptions& common, bool machine_verb) {
  ReporterOptions r;
  r.json = common.json;
  r.verbose = common.verbose;
  r.tty = ::isatty(STDOUT_FILENO) == 1;
  r.quiet_hello = machine_verb;
  return r;
}

int with_machine(const CommonOptions& common, const std::function<int(Machine&)>& verb,
                 const std::string& program) {
  ReporterOptions options = reporter_options(common, true);
  options.program = program;
  Reporter reporter(options);
  std::string name;
  int code = 0;
  std::optional<SerialPort> port;
  if (open_port(common, reporter, port, &name, &code)) {
    Machine machine(common, reporter, *port, static_cast<uint8_t>(std::random_device{}()));
    code = verb(machine);
  }
  port.reset();
  reporter.close_output();
  return code;
}

}  // namespace autoseal::sealsend
