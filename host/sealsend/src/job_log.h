// The job log (issue 12): one JSON line for every job sealsend ran against a controller, appended
// to the machine's own file, so that a plant can trace what was done to each part: the codes file
// and its SHA-256, the port and the machine, the controller's firmware and session, start and end,
// the codes executed, the pauses, the faults, how the job ended, its measured time and the
// prediction of its time and bead. The record is built and written once the job's session is
// over, never while the link is kept alive; a log that cannot be written is a warning only.
#ifndef AUTOSEAL_SEALSEND_JOB_LOG_H
#define AUTOSEAL_SEALSEND_JOB_LOG_H

#include <chrono>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "autoseal/codes_file.h"
#include "autoseal/sender/session.h"

namespace autoseal::sealsend {

inline constexpr const char* kJobLogSchema = "autoseal-job-log 1";

using WallClock = std::chrono::system_clock;

// Which machine a log belongs to: the USB serial number of its port when it has one, else the
// port's path; `name` is either made safe for a file name.
struct MachineIdentity {
  std::string name;
  std::string from;  // "usb_serial" or "port"
};
MachineIdentity machine_identity(const std::string& usb_serial, const std::string& port_path);

// $XDG_STATE_HOME/autoseal/jobs/<machine>.jsonl, else ~/.local/state/autoseal/jobs/<machine>.jsonl;
// "" with the reason in *problem when neither variable is an absolute path.
std::string default_job_log_path(const std::string& machine, std::string* problem);

// Lower-case hex SHA-256 (OpenSSL's EVP); throws std::runtime_error when libcrypto fails.
std::string sha256_hex(std::string_view bytes);

// "2025-01-31T14:05:09.123Z".
std::string iso8601_utc_ms(WallClock::time_point t);

// What the job's session says that the record needs beyond its outcome: each pause (from the
// controller's hold to its resume) and when the codes ran. Watches the session through
// RunnerOptions::job_watcher.
class JobTrace : public sender::SessionObserver {
 public:
  struct Pause {
    uint32_t index = 0;  // every code below it executed when the hold began
    std::string reason;  // hold_reason_name: "paused by host", "link lost", "feed hold button"
    WallClock::time_point at;
    std::optional<double> held_s;  // until the controller ran again; none if the job ended held
  };

  void on_progress(const sender::Progress& progress) override;
  void on_notice(sender::Severity severity, const char* kind, const std::string& text) override;

  const std::vector<Pause>& pauses() const { return pauses_; }
  // From START's acknowledgement to the last code reported executed; none if no code ran.
  std::optional<double> run_s() const;

 private:
  std::vector<Pause> pauses_;
  bool holding_ = false;
  sender::TimePoint hold_began_{};
  uint32_t done_index_ = 0;
  std::optional<sender::TimePoint> streaming_since_;
  std::optional<sender::TimePoint> last_code_at_;
};

// What sealsend knows of the job besides its session.
struct JobFacts {
  WallClock::time_point start;  // the job's session began (after the travel to the start)
  WallClock::time_point end;    // it ended
  double session_s = 0;         // the same span on the steady clock
  std::string codes_path;       // absolute
  std::string_view codes_bytes; // the file as sealsend read it
  const CodesFile* file = nullptr;
  std::string port;
  MachineIdentity machine;
  std::string resume_command;   // as the summary printed it, "" when none
};

// The record without the prediction (main adds "predicted" once the port is closed).
nlohmann::json job_record(const JobFacts& facts, const sender::StreamSession& session,
                          const JobTrace& trace);

// Appends record.dump() and a newline to `path` in one write with O_APPEND (concurrent senders
// never interleave records), creating the file's folder when missing. Returns "" or the problem,
// naming the file and the OS error.
std::string append_job_record(const std::string& path, const nlohmann::json& record);

}  // namespace autoseal::sealsend

#endif  // AUTOSEAL_SEALSEND_JOB_LOG_H
