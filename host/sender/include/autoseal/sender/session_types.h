// The words the sender's parts and their users share: the job, the timings and options, the
// phases, progress, statistics and outcome, and the two injected interfaces (LinkWriter for the
// bytes out, SessionObserver for everything reported). Declarations only; session.h is the
// session itself and includes this.
#ifndef AUTOSEAL_SENDER_SESSION_TYPES_H
#define AUTOSEAL_SENDER_SESSION_TYPES_H

#include <array>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>

#include "autoseal/direction_code.h"
#include "autoseal/messages.h"
#include "autoseal/sender/exit_code.h"
#include "autoseal/sender/rtt_estimator.h"

namespace autoseal::sender {

using Clock = std::chrono::steady_clock;
using TimePoint = Clock::time_point;

// Where the session's bytes go: the serial port in sealsend, a simulated line in tests. Each call
// is one whole wire frame; it must not call back into the session.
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
  // Where code first_index starts, lattice steps from machine zero (START's start point).
  int32_t start_x_steps = 0;
  int32_t start_y_steps = 0;
};

// How long a sender says nothing after opening the port, waiting for a HELLO of its own. A Mega
// that the open reset is in its stk500v2 bootloader for 836 ms (measured in simavr with Debian's
// build), and any byte in that time keeps the bootloader listening for a programmer instead of
// starting the controller; so this stays above it.
inline constexpr Duration kConnectProbeAfter = std::chrono::milliseconds(1000);
inline constexpr Duration kConnectProbeInterval = std::chrono::milliseconds(250);
inline constexpr Duration kConnectTimeout = std::chrono::milliseconds(3000);  // no HELLO: nobody there

// Times the session works with. The defaults are the protocol's; tests shorten some.
struct SessionTiming {
  // Then CONNECT; 0 on a port this run already talked through (no reset on open: ask at once).
  Duration connect_probe_after = kConnectProbeAfter;
  Duration connect_probe_interval = kConnectProbeInterval;  // 8 tries before the timeout
  Duration connect_timeout = kConnectTimeout;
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
  InternalFault internal_fault = InternalFault::kNone;  // FAULT(INTERNAL)'s sub-reason
  uint8_t fault_detail = 0;      // StatusMsg::fault_detail: the switch, the homing failure
  std::optional<NakReason> refusal;  // START refused (NOT_HOMED, NOT_AT_START, OUTSIDE_TRAVEL)
  bool operator_abort = false;   // the board's abort button ended the job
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

}  // namespace autoseal::sender

#endif  // AUTOSEAL_SENDER_SESSION_TYPES_H
