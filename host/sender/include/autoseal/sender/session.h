// The streaming session of sealsend as a pure state machine: it is fed received bytes, user
// requests and the current time, writes frames through an injected LinkWriter and reports through
// an injected SessionObserver. No I/O, no clock, no threads inside, so every path (loss, reset,
// fault, abort) is unit-tested with made-up time and messages; sealsend wires it to Boost.Asio.
//
// The rules it follows are docs/protocol.md's: handshake (silence, HELLO, CONNECT after a
// second), version and step-geometry checks, START, CODES within credit, cumulative ACKs,
// go-back-N on NAK and on an adaptive timeout, heartbeats, stop-and-wait commands, reset and
// link-loss detection. What it adds on the host side is described in docs/sealsend.md.
//
// StreamSession is the coordinator of its parts, each with its own header: Link (seq numbers,
// writing, the per-seq record), Handshake (port open to running job), CodeStream (credit,
// go-back-N, timeout, frame size), CommandChannel (stop-and-wait commands) and Verdict (how the
// job ended). The session owns the phase, routes each controller message to the part it
// concerns (session_answers.cpp), runs the timers, pause and resume, heartbeats, the link
// watchdog and reset detection, and reports (session.cpp).
#ifndef AUTOSEAL_SENDER_SESSION_H
#define AUTOSEAL_SENDER_SESSION_H

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "autoseal/frame.h"
#include "autoseal/messages.h"
#include "autoseal/sender/code_stream.h"
#include "autoseal/sender/command_channel.h"
#include "autoseal/sender/handshake.h"
#include "autoseal/sender/link.h"
#include "autoseal/sender/rtt_estimator.h"
#include "autoseal/sender/session_types.h"
#include "autoseal/sender/verdict.h"

namespace autoseal::sender {

class StreamSession {
 public:
  // `job.codes` must outlive the session. The job is [job.first_index, job.codes.size()).
  StreamSession(const Job& job, const SessionOptions& options, LinkWriter& writer,
                SessionObserver& observer);

  // Right after the port opened: sends the lone 0x00 and starts waiting for HELLO.
  void begin(TimePoint now);
  // Bytes read from the port, in order.
  void on_bytes(std::span<const uint8_t> bytes, TimePoint now);
  // Runs timers (retransmission, heartbeat, link watchdog, ...); call at next_deadline() or later.
  void service(TimePoint now);
  // The earliest time service() has something to do; TimePoint::max() when nothing is pending.
  TimePoint next_deadline() const;

  // User requests. A second abort while the first is unconfirmed gives up waiting.
  void request_pause(TimePoint now);
  void request_resume(TimePoint now);
  void toggle_pause(TimePoint now);
  void request_abort(TimePoint now);
  // The port reported an error or closed (e.g. the USB adapter was unplugged).
  void on_port_failed(const std::string& reason, TimePoint now);

  bool finished() const { return phase_ == Phase::kFinished; }
  const Outcome& outcome() const { return verdict_.outcome(); }
  Phase phase() const { return phase_; }
  Progress progress() const;
  const SessionStats& stats() const { return stats_; }
  const RttEstimator& rtt() const { return rtt_; }
  const std::optional<HelloMsg>& hello() const { return handshake_.hello(); }
  const std::optional<StatusMsg>& last_status() const { return last_status_; }
  uint32_t end_index() const { return stream_.end_index(); }
  uint8_t next_seq() const { return link_.next_seq(); }  // for a session after this one

 private:
  void receive_byte(uint8_t byte, TimePoint now);
  void handle_frame(uint8_t type, const uint8_t* body, size_t size, TimePoint now);
  void handle_invalid(const char* problem);
  void on_hello_msg(const HelloMsg& hello, TimePoint now);
  void on_ack_msg(const AckMsg& ack, TimePoint now);
  void on_nak_msg(const NakMsg& nak, TimePoint now);
  void on_status_msg(const StatusMsg& status, TimePoint now);
  bool same_session(uint32_t session_id, TimePoint now);
  void on_command_acked(const AckMsg& ack, TimePoint now);
  void on_command_refused(const NakMsg& nak, TimePoint now);
  void on_command_timeout(TimePoint now);
  template <typename Message>
  void reissue(const Message& message, const char* what, ControllerState state, TimePoint now);

  void follow(const HandshakeStep& step, TimePoint now);
  void start_job_acked(uint32_t next_index, uint32_t credit, TimePoint now);
  void pump(TimePoint now);
  void enter_finishing(TimePoint now);
  void decide_finished_job(TimePoint now);
  void start_abort(ExitCode code, const std::string& message, TimePoint now);
  void suspect_reset(uint32_t new_session, const std::string& how, TimePoint now);
  void controller_reset(uint32_t new_session, const std::string& how,
                        std::optional<uint32_t> exact_done, TimePoint now);
  void finish(const Ending& ending);
  void report_progress();
  void notice(Severity severity, const char* kind, const std::string& text);
  void quality(bool good);
  TimePoint heartbeat_deadline() const;

  SessionOptions options_;
  SessionObserver& observer_;
  Phase phase_ = Phase::kNotStarted;
  SessionStats stats_;
  RttEstimator rtt_;
  // The parts, each in its own header; the session wires them and owns the phase.
  Link link_;
  CommandChannel commands_;
  Verdict verdict_;
  CodeStream stream_;
  Handshake handshake_;

  FrameDecoder decoder_;
  std::vector<uint8_t> rx_raw_;
  TimePoint last_rx_{};  // last valid frame
  std::optional<StatusMsg> last_status_;
  std::optional<ControllerState> state_;
  HoldReason hold_reason_ = HoldReason::kNone;

  // A frame from another session arrived mid-job: waiting for the new session's HELLO, which
  // says how far the old one got.
  bool reset_pending_ = false;
  TimePoint reset_deadline_{};
  uint32_t reset_session_ = 0;
  std::string reset_how_;

  bool want_paused_ = false;
  bool paused_confirmed_ = false;
  bool need_resume_ = false;   // the controller held on its own (link lost): RESUME
  bool operator_hold_ = false; // the board's feed hold: the operator resumes it
  int abort_requests_ = 0;

  double quality_ = 1.0;
  uint32_t last_reported_done_ = UINT32_MAX;
  uint32_t last_reported_acked_ = UINT32_MAX;
  std::optional<ControllerState> last_reported_state_;
  bool last_reported_paused_ = false;
};

}  // namespace autoseal::sender

#endif  // AUTOSEAL_SENDER_SESSION_H
