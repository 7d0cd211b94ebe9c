// What sealsend shows while a job runs: a live progress bar on a terminal, plain log lines
// otherwise, JSON lines with --json, hex dumps of every frame with -v, and the final summary.
// Everything goes through one OutputQueue (host/output_queue): the I/O loop that calls the
// reporter never waits for whoever reads stdout and stderr; lines a stalled reader cannot take are
// dropped and counted, and the count is reported in the output and the summary.
#ifndef AUTOSEAL_SEALSEND_REPORTER_H
#define AUTOSEAL_SEALSEND_REPORTER_H

#include <cstdio>
#include <string>

#include <nlohmann/json.hpp>

#include "autoseal/output_queue.h"
#include "autoseal/sender/session.h"

namespace autoseal::sealsend {

// Output that may wait unwritten for a stalled reader before lines are dropped, on top of what the
// pipe or terminal itself holds (a pipe: 64 KiB): about 150 lines of -v frame dumps (several
// seconds of a job) or 80 JSON events. A reader who comes back gets the oldest lines, a note of
// how many were dropped, and then the newest, not a backlog of minutes.
constexpr size_t kOutputQueueBytes = 16 * 1024;

// The note that marks a gap, and the summary's line about it.
std::string dropped_lines_text(uint64_t lines);

struct ReporterOptions {
  bool json = false;     // JSON lines on stdout instead of human text
  bool verbose = false;  // hex-dump every frame on stderr
  bool tty = false;      // stdout is a terminal: live progress bar
  bool quiet_hello = false;  // the controller's HELLO only with --verbose (machine verbs)
  std::string program = "sealsend";  // the prefix of its lines ("sealcal" for sealcal teach)
};

class Reporter : public sender::SessionObserver {
 public:
  explicit Reporter(const ReporterOptions& options, size_t output_queue_bytes = kOutputQueueBytes);

  void on_frame_sent(uint8_t type, uint8_t seq, std::span<const uint8_t> wire) override;
  void on_frame_received(uint8_t type, uint8_t seq, std::span<const uint8_t> wire) override;
  void on_invalid_frame(const char* problem, std::span<const uint8_t> wire) override;
  void on_hello(const HelloMsg& hello) override;
  void on_status(const StatusMsg& status) override;
  void on_progress(const sender::Progress& progress) override;
  void on_notice(sender::Severity severity, const char* kind, const std::string& text) override;
  void on_finished(const sender::Outcome& outcome) override;

  // A line for the user (info) or an error; keeps the progress bar intact.
  void info(const std::string& text);
  void error(const std::string& text);
  // A warning that is never dropped, on stderr (with --json also a `notice` event of `kind`).
  void warning(const char* kind, const std::string& text);
  void event(nlohmann::json j);  // --json only: adds "t" and prints one line (may be dropped)
  // A verb's result text on stdout, in order with the other output and never dropped.
  void text(const std::string& text);
  // A line redrawn in place on a terminal (the jog's live position); nothing otherwise.
  void live_line(const std::string& text);

  // The summary after the job: result, codes, time, wire bytes, retransmits, invalid frames, RTT.
  void summary(const sender::StreamSession& session, const std::string& resume_command);

  const ReporterOptions& options() const { return options_; }

  // Waits until all output has reached the reader (or the reader is gone): the one place sealsend
  // waits for it, once the job is over and the port closed. Further output is dropped.
  void close_output() { output_.close(); }


 private:
  void draw_bar(bool force);
  std::string clear_bar();  // the text that clears a visible bar ("" if none)
  void out_line(const std::string& text);  // stdout, may be dropped
  void keep_event(nlohmann::json j);  // event() that is never dropped (the summary)
  void dump(const char* direction, const char* what, std::span<const uint8_t> wire);
  double elapsed_s() const;

  ReporterOptions options_;
  sender::TimePoint start_;
  sender::TimePoint job_start_{};
  uint32_t job_start_done_ = 0;
  sender::Progress progress_;
  bool have_progress_ = false;
  bool bar_visible_ = false;
  sender::TimePoint last_draw_{};
  sender::TimePoint last_plain_{};
  uint32_t last_plain_done_ = 0;
  std::optional<ControllerState> last_state_;
  uint32_t last_hello_session_ = 0;
  OutputQueue output_;  // last: constructed after, closed before the fields its gap note reads
};

}  // namespace autoseal::sealsend

#endif  // AUTOSEAL_SEALSEND_REPORTER_H
