// sealsend's verbs beside the job (home, where, goto, jog, config), the Machine they run on and
// the pieces job_setup.cpp shares (the settings list check, a travel move): each verb opens one
// MachineSession on the port and turns its outcome into output and an exit code.
#ifndef AUTOSEAL_SEALSEND_MACHINE_COMMANDS_H
#define AUTOSEAL_SEALSEND_MACHINE_COMMANDS_H

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "autoseal/codes_file.h"
#include "autoseal/sender/machine_frame.h"
#include "autoseal/sender/machine_session.h"
#include "autoseal/sender/settings_table.h"
#include "job_runner.h"
#include "reporter.h"
#include "serial_port.h"

namespace autoseal::sealsend {

// The options every verb shares.
struct CommonOptions {
  std::string port;
  uint32_t baud = 115200;
  bool json = false;
  bool verbose = false;
  bool clear_fault = false;
  bool no_keys = false;
  double connect_timeout_s = 3.0;
  double link_timeout_s = 2.0;
};

// The open port and what one sealsend run has learnt through it: later sessions continue the
// seq numbers and ask for HELLO at once (the board did not reset: HUPCL is cleared).
class Machine {
 public:
  Machine(const CommonOptions& options, Reporter& reporter, SerialPort& port, uint8_t first_seq)
      : options_(options), reporter_(reporter), port_(port), next_seq_(first_seq) {}

  sender::MachineOptions machine_options() const;
  sender::SessionOptions stream_options() const;
  // Runs one machine session with `hooks`; remembers the seq and that the port was talked through.
  MachineRun run(const MachineHooks& hooks, bool keyboard = false, bool keep_going = false);
  // Runs `ops` one after the other, then closes.
  MachineRun run_ops(const std::vector<sender::MachineOp>& ops);
  void note_seq(uint8_t next) {
    next_seq_ = next;
    talked_ = true;
  }
  uint8_t next_seq() const { return next_seq_; }
  bool talked() const { return talked_; }
  Reporter& reporter() { return reporter_; }
  SerialPort& port() { return port_; }
  const CommonOptions& options() const { return options_; }

 private:
  const CommonOptions& options_;
  Reporter& reporter_;
  SerialPort& port_;
  uint8_t next_seq_;
  bool talked_ = false;
};

// The result of a machine session that stopped for a reason sealsend found itself.
struct LocalEnding {
  int code = 0;
  std::string message;
};

// The controller's settings list differs in length from this sealsend's (the ids would not mean
// the same names): what to tell the user; nullopt when it matches (or before HELLO).
std::optional<std::string> settings_list_mismatch(const std::optional<HelloMsg>& hello);

// One travel move to `target` (valve closed, nozzle up) through the machine session, `doing`
// announced; refused before anything moves when the target lies outside the travel ("`what` X,Y
// is outside the travel ...; `refused`"), which the result's `refused` then holds. `query_after`
// asks for a STATUS once the move is done (the position to report).
struct TravelRun {
  MachineRun run;
  std::optional<LocalEnding> refused;
};
TravelRun travel_to(Machine& machine, sender::MachineMm target, const char* what, const char* refused,
                    const char* doing, bool query_after);

// The end of a verb: the message (an error on stderr, or the result line) and the exit code.
int finish_verb(Reporter& reporter, const char* verb, const sender::MachineOutcome& outcome,
                const std::string& done_text);

int home_command(Machine& machine);
int where_command(Machine& machine);
int goto_command(Machine& machine, const std::string& x_text, const std::string& y_text);
int jog_command(Machine& machine);
int config_list_command(Machine& machine);
int config_set_command(Machine& machine, const std::string& name, const std::string& value, bool save);
int config_save_command(Machine& machine, const std::string& file);
int config_load_command(Machine& machine, const std::string& file);

// Local checks of `config set` and `config load` (before any port is opened): exit 2 with the
// message on stderr, or 0.
int check_config_set(const std::string& name, const std::string& value, Reporter& reporter);
int check_config_file(const std::string& file, Reporter& reporter,
                      std::vector<sender::SettingAssignment>* assignments);

}  // namespace autoseal::sealsend

#endif  // AUTOSEAL_SEALSEND_MACHINE_COMMANDS_H
