// The streaming session of sealsend as a pure state machine: it is fed received bytes, user
// requests and the current time, writes frames through an injected LinkWriter and reports through
// an injected SessionObserver. No I/O, no clock, no threads inside, so every path (loss, reset,
// fault, abort) is unit-tested with made-up time and messages; sealsend wires it to Boost.Asio.
//
// The rules it follows are docs/protocol.md's: handshake (lone 0x00, HELLO, CONNECT after a
// second), version and step-geometry checks, START, CODES within credit, cumulative ACKs,
// go-back-N on NAK and on an adaptive timeout, heartbeats, stop-and-wait commands, reset and
// link-loss detection. What it adds on the host side is described in docs/sealsend.md.
#ifndef AUTOSEAL_SENDER_SESSION_H
#define AUTOSEAL_SENDER_SESSION_H

#include <array>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "autoseal/direction_code.h"
#include "autoseal/frame.h"
#include "autoseal/messages.h"
#include "autoseal/sender/exit_code.h"
#include "autoseal/sender/rtt_estimator.h"

namespace autoseal::sender {

using Clock = std::chrono::steady_clock;
using TimePoint = Clock::time_point;

// Where the session's bytes go: the serial port in sealsend, a simulated line in tests. Each call
// is one whole wire frame (or the lone 0x00 flush); it must not call back into the session.
class LinkWriter {
 public:
  virtual ~LinkWriter() = default;
  virtual void write(std::span<const uint8_t> bytes) = 0;
};

// The part of a job to run: codes [first_index, codes.size()) of the file.
struct Job {
  std::span<const DirectionCode> codes;  // the whole file; index i is absolute index i
  uint32_t first_index = 0;              // --resume-from
  std::optional<double> step_mm;         // the file's header, if it has one
};

// Times the session works with. The defaults are the protocol's; tests shorten some.
struct SessionTiming {
  Duration connect_probe_after = std::chrono::milliseconds(1000);  // then CONNECT
  Duration connect_probe_interval = std::chrono::milliseconds(250);  // 8 tries before the timeout
  Duration connect_timeout = std::chrono::milliseconds(3000);      // no HELLO: nobody there
  Duration heartbeat_interval = std::chrono::milliseconds(100);
  Duration link_timeout = std::chrono::milliseconds(2000);         // no valid frame: link lost
  Duration command_timeout = std::chrono::milliseconds(2000);      // PAUSE never answered: ABORT
  // While nothing moves, commands are retried longer: a noisy line still gets through. Before
  // the job: the handshake's GET_STATUS, CLEAR_FAULT, ABORT of an earlier job and START; during
  // it: RESUME, which is only ever sent to a controller that holds (or is stopping to hold).
  Duration prejob_command_timeout = std::chrono::milliseconds(10000);
  Duration resume_timeout = std::chrono::milliseconds(10000);
  Duration abort_timeout = std::chrono::milliseconds(2000);        // ABORT never confirmed
  Duration final_status_timeout = std::chrono::milliseconds(500);  // STATUS after the last code
  Duration reset_hello_wait = std::chrono::milliseconds(1000);  // for the HELLO after a reset
  Duration initial_rto = std::chrono::milliseconds(250);
  Duration min_rto = std::chrono::milliseconds(50);
  Duration max_rto = std::chrono::milliseconds(1000);
  Duration min_poll_interval = std::chrono::milliseconds(5);  // earliest credit poll
};

struct SessionOptions {
  SessionTiming timing;
  uint8_t first_seq = 0;         // sealsend draws it at random so a new run never repeats a seq
  bool clear_fault = false;      // send CLEAR_FAULT when the controller is in FAULT at connect
  bool abort_stale_job = true;   // ABORT a job an earlier run left RUNNING/HOLD before START
  double step_tolerance_um = 0.5;
  size_t max_frames_in_flight = 64;  // CODES frames; far below 256 so seqs never alias
};

enum class Phase : uint8_t {
  kNotStarted,
  kConnecting,     // waiting for HELLO
  kQuerying,       // GET_STATUS before the job
  kClearing,       // CLEAR_FAULT or ABORT of an earlier run's job, before START
  kStarting,       // START sent, not yet acknowledged
  kStreaming,      // the job runs
  kFinishing,      // the job seems over: fetching the final STATUS
  kAborting,       // ABORT sent, waiting for motors off
  kFinished,
};
const char* phase_name(Phase phase);

// A snapshot for progress displays.
struct Progress {
  Phase phase = Phase::kNotStarted;
  uint32_t first_index = 0;
  uint32_t end_index = 0;
  uint32_t done_index = 0;   // every code below it executed
  uint32_t acked_index = 0;  // every code below it queued or executed (controller's next_index)
  uint32_t sent_index = 0;   // the next index the host will send
  std::optional<ControllerState> state;
  HoldReason hold_reason = HoldReason::kNone;
  bool paused = false;       // the user asked for a pause
  double link_quality = 1.0; // 0..1, recent share of exchanges without loss or error
  Duration srtt{0};
  double codes_per_second = 0.0;  // execution rate, measured
};

struct SessionStats {
  uint64_t tx_bytes = 0;
  uint64_t rx_bytes = 0;
  uint64_t tx_frames = 0;
  uint64_t rx_frames = 0;        // valid frames
  std::array<uint64_t, 16> tx_by_type{};  // index: type & 0x0F
  std::array<uint64_t, 16> rx_by_type{};
  uint64_t tx_code_bytes = 0;    // bytes of CODES frames
  uint64_t tx_heartbeat_bytes = 0;
  uint64_t invalid_frames = 0;   // bad COBS/CRC/length/too short/too long, unknown or bad body
  uint64_t codes_sent = 0;       // codes put on the wire, retransmissions included
  uint64_t codes_retransmitted = 0;
  uint64_t code_frames_retransmitted = 0;  // CODES frames carrying an index sent before
  uint64_t command_retransmits = 0;
  uint64_t rewinds = 0;          // go-back-N restarts
  uint64_t timeouts = 0;         // retransmission timer expiries
  std::array<uint64_t, kNakReasonCount> naks{};  // by reason
  uint64_t stale_answers = 0;    // NAKs about frames a rewind had already replaced
  uint64_t heartbeats = 0;
  uint32_t max_in_flight_codes = 0;
  uint32_t min_frame_codes = 0;  // smallest CODES frame size the loss adaptation chose
};

// What the job came to.
struct Outcome {
  ExitCode code = ExitCode::kDone;
  std::string message;           // one or more lines a user can act on
  uint32_t done_index = 0;       // every code below it is known executed
  bool done_index_exact = false; // after a reset: done_index is what the controller reported
  uint32_t acked_index = 0;      // codes below it had reached the controller
  bool job_started = false;      // START was acknowledged
  bool motors_off_confirmed = false;
  std::optional<FaultCode> fault;
  std::optional<uint32_t> new_session_id;  // after a reset
};

enum class Severity : uint8_t { kDebug, kInfo, kWarning, kError };

// Everything the session reports. All hooks default to nothing.
class SessionObserver {
 public:
  virtual ~SessionObserver() = default;
  virtual void on_frame_sent(uint8_t /*type*/, uint8_t /*seq*/, std::span<const uint8_t> /*wire*/) {}
  // A valid frame (wire bytes up to and including its delimiter).
  virtual void on_frame_received(uint8_t /*type*/, uint8_t /*seq*/, std::span<const uint8_t> /*wire*/) {}
  // An invalid frame; `problem` says why ("bad CRC", "bad COBS", "bad ACK body", ...).
  virtual void on_invalid_frame(const char* /*problem*/, std::span<const uint8_t> /*wire*/) {}
  virtual void on_hello(const HelloMsg& /*hello*/) {}
  virtual void on_status(const StatusMsg& /*status*/) {}
  virtual void on_progress(const Progress& /*progress*/) {}
  // `kind` is a stable word for --json ("retransmit", "hold", "pause", ...).
  virtual void on_notice(Severity /*severity*/, const char* /*kind*/, const std::string& /*text*/) {}
  virtual void on_finished(const Outcome& /*outcome*/) {}
};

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
  const Outcome& outcome() const { return outcome_; }
  Phase phase() const { return phase_; }
  Progress progress() const;
  const SessionStats& stats() const { return stats_; }
  const RttEstimator& rtt() const { return rtt_; }
  const std::optional<HelloMsg>& hello() const { return hello_; }
  const std::optional<StatusMsg>& last_status() const { return last_status_; }
  uint32_t end_index() const { return end_; }

 private:
  struct SentFrame {
    bool valid = false;
    bool answered = false;
    bool retransmitted = false;  // a command sent again with the same seq (Karn: no RTT sample)
    bool in_job = false;         // sent after START was acknowledged
    MessageType type = MessageType::kHeartbeat;
    TimePoint sent;
    uint32_t generation = 0;
    uint32_t first_index = 0;  // CODES only
    uint32_t end_index = 0;
  };
  struct InFlight {
    uint8_t seq;
    uint32_t first_index;
    uint32_t end_index;
    TimePoint sent;
  };
  struct Command {
    bool active = false;
    MessageType type = MessageType::kGetStatus;
    uint8_t seq = 0;
    std::vector<uint8_t> wire;
    TimePoint first_sent;
    TimePoint deadline;  // next retransmission
    TimePoint give_up;
    Duration window{};   // from (re)issue to giving up
    int reissues = 0;    // sent again with a fresh seq after an ACK showed no effect
  };

  template <typename Message>
  uint8_t send_message(const Message& message, TimePoint now);
  void send_wire(std::span<const uint8_t> wire, uint8_t type, uint8_t seq, TimePoint now);
  template <typename Message>
  void issue_command(const Message& message, TimePoint now, Duration give_up_after);
  void retransmit_command(TimePoint now);
  Duration command_retry_interval() const;
  void on_command_timeout(TimePoint now);

  void handle_frame(uint8_t type, uint8_t seq, const uint8_t* body, size_t size, TimePoint now);
  void handle_invalid(const char* problem, TimePoint now);
  void on_hello_msg(const HelloMsg& hello, TimePoint now);
  void on_ack_msg(const AckMsg& ack, TimePoint now);
  void on_nak_msg(const NakMsg& nak, TimePoint now);
  void on_status_msg(const StatusMsg& status, TimePoint now);
  bool same_session(uint32_t session_id, TimePoint now);
  void on_command_acked(const AckMsg& ack, TimePoint now);
  void on_command_refused(const NakMsg& nak, TimePoint now);

  void send_start(TimePoint now);
  void start_job_acked(uint32_t next_index, uint32_t credit, TimePoint now);
  bool holds_our_job_untouched(const StatusMsg& status) const;
  void note_indices(uint32_t next_index, uint32_t done_index, TimePoint now);
  void rewind(const char* why, TimePoint now);
  void record_frame_fate(bool delivered);
  void pump(TimePoint now);
  bool send_codes_frame(TimePoint now);
  void enter_finishing(TimePoint now);
  void decide_finished_job(TimePoint now);
  void start_abort(ExitCode code, const std::string& message, TimePoint now);
  void suspect_reset(uint32_t new_session, const std::string& how, TimePoint now);
  void controller_reset(uint32_t new_session, const std::string& how,
                        std::optional<uint32_t> exact_done, TimePoint now);
  void fault(FaultCode fault, const std::string& context, TimePoint now);
  void finish(ExitCode code, const std::string& message, TimePoint now);
  void report_progress();
  void notice(Severity severity, const char* kind, const std::string& text);
  void quality(bool good);
  TimePoint rto_deadline() const;
  TimePoint heartbeat_deadline() const;
  std::string resume_hint() const;

  Job job_;
  SessionOptions options_;
  LinkWriter& writer_;
  SessionObserver& observer_;
  uint32_t end_;

  Phase phase_ = Phase::kNotStarted;
  FrameDecoder decoder_;
  std::vector<uint8_t> rx_raw_;
  uint8_t next_seq_;
  std::array<SentFrame, 256> sent_{};
  Command command_;

  std::optional<HelloMsg> hello_;
  std::optional<StatusMsg> last_status_;
  uint32_t session_id_ = 0;
  TimePoint connect_deadline_{};
  TimePoint next_probe_{};
  TimePoint last_tx_{};
  TimePoint last_rx_{};  // last valid frame
  TimePoint finish_deadline_{};

  bool start_sent_ = false;
  // A frame from another session arrived mid-job: waiting for the new session's HELLO, which
  // says how far the old one got.
  bool reset_pending_ = false;
  TimePoint reset_deadline_{};
  uint32_t reset_session_ = 0;
  std::string reset_how_;
  bool job_started_ = false;
  uint32_t frame_codes_ = 1;   // codes per CODES frame now
  uint32_t max_frame_codes_ = 1;  // the most HELLO and the queue allow
  double frame_loss_ = 0.0;    // recent share of CODES frames lost (EWMA)
  int frames_since_resize_ = 0;
  uint32_t low_water_ = 1;     // queue estimate below which a partial frame goes out
  uint32_t next_to_send_ = 0;
  uint32_t acked_next_ = 0;
  uint32_t done_ = 0;
  uint32_t high_sent_ = 0;     // one past the highest index ever sent
  uint32_t window_end_ = 0;    // codes below it fit in the controller's queue
  TimePoint window_time_{};    // when window_end_ was learnt
  std::deque<InFlight> in_flight_;
  uint32_t generation_ = 0;
  bool rewind_pending_ = false;
  std::optional<ControllerState> state_;
  HoldReason hold_reason_ = HoldReason::kNone;

  bool want_paused_ = false;
  bool paused_confirmed_ = false;
  bool need_resume_ = false;   // the controller held on its own (link lost): RESUME

  ExitCode abort_code_ = ExitCode::kAborted;
  std::string abort_message_;
  int abort_requests_ = 0;
  int start_refusals_ = 0;

  double rate_cps_ = 0.0;
  TimePoint rate_time_{};
  uint32_t rate_done_ = 0;
  double quality_ = 1.0;
  uint32_t last_reported_done_ = UINT32_MAX;
  uint32_t last_reported_acked_ = UINT32_MAX;
  std::optional<ControllerState> last_reported_state_;
  bool last_reported_paused_ = false;

  RttEstimator rtt_;
  SessionStats stats_;
  Outcome outcome_;
};

}  // namespace autoseal::sender

#endif  // AUTOSEAL_SENDER_SESSION_H
