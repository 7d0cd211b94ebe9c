// The machine commands of sealsend (everything but streaming a job) as a pure state machine,
// like StreamSession: bytes, time and requests in, frames and reports out, no I/O. It connects
// (HELLO, then CONNECT probes after kConnectProbeAfter of silence, the protocol check, GET_STATUS), then runs queued
// operations one at a time: STATUS queries, HOME (waits through HOMING to IDLE and homed),
// MOVE_TO (through MOVING to IDLE), JOG (relative: to IDLE; continuous: refreshed every
// jog_refresh, well inside the controller's 200 ms dead-man, until stopped), GET/SET/SAVE of
// settings (SETTING matched by request_seq; a save waits until kFlagSettingsSaving clears). Every
// command goes through the CommandChannel (retries with the same seq, a window, reissues). Once
// connected it asks for STATUS every poll_interval, and (but while a settings command waits)
// never lets poll_interval pass without a frame: a command still unanswered then (its answer
// lost) is sent again with its seq at once, not only at its RTO. That is the heartbeat the
// controller's link timeout needs while anything moves. A HOME or MOVE_TO that the controller's link watchdog stopped (STATUS: IDLE with
// hold_reason link lost) goes again, up to kMaxLinkStopRetries times (then exit 5); one that the
// abort button or an ABORT stopped never does. request_abort() sends ABORT and waits for motors
// off. Refusals (NAK) and faults end the session with a named error (exit 4).
#ifndef AUTOSEAL_SENDER_MACHINE_SESSION_H
#define AUTOSEAL_SENDER_MACHINE_SESSION_H

#include <cstdint>
#include <deque>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "autoseal/frame.h"
#include "autoseal/messages.h"
#include "autoseal/sender/command_channel.h"
#include "autoseal/sender/connect_wait.h"
#include "autoseal/sender/link.h"
#include "autoseal/sender/machine_frame.h"
#include "autoseal/sender/rtt_estimator.h"
#include "autoseal/sender/session_types.h"

namespace autoseal::sender {

struct MachineTiming {
  // 0 on a port this run already talked through (the board did not reset): CONNECT at once.
  Duration connect_probe_after = kConnectProbeAfter;
  Duration connect_probe_interval = kConnectProbeInterval;
  Duration connect_timeout = kConnectTimeout;
  Duration command_timeout = std::chrono::milliseconds(2000);  // one command's window
  Duration poll_interval = std::chrono::milliseconds(100);     // STATUS while moving (heartbeat)
  Duration jog_refresh = std::chrono::milliseconds(80);        // below kJogDeadManMs
  Duration abort_timeout = std::chrono::milliseconds(2000);
  Duration initial_rto = std::chrono::milliseconds(250);
  Duration min_rto = std::chrono::milliseconds(50);
  Duration max_rto = std::chrono::milliseconds(1000);
};

struct MachineOptions {
  MachineTiming timing;
  uint8_t first_seq = 0;
  bool clear_fault = false;  // CLEAR_FAULT when the controller is in FAULT at connect
  // false (interactive jog): a refused operation is a warning and the session goes on.
  bool refusals_end_session = true;
};

struct MachineOp {
  enum class Kind : uint8_t {
    kStatus,
    kHome,
    kMoveTo,
    kJog,      // relative (waits to rest) or continuous (refreshed until kJogStop)
    kJogStop,  // JOG(0, 0): stops a continuous jog, waits to rest
    kGetSetting,
    kSetSetting,
    kSaveSettings,
    kAbortJob,  // ABORT of a job an earlier run left (RUNNING, HOLD): waits for motors off
  };
  Kind kind = Kind::kStatus;
  uint8_t axes = kHomeX | kHomeY;
  int32_t x_counts = 0;  // MOVE_TO target, JOG delta or direction
  int32_t y_counts = 0;
  uint32_t speed_um_s = 0;
  bool continuous = false;
  uint8_t setting_id = 0;
  int32_t value = 0;

  static MachineOp status() { return {}; }
  static MachineOp home(uint8_t axes = kHomeX | kHomeY);
  static MachineOp move_to(int32_t x, int32_t y, uint32_t speed_um_s = 0);
  static MachineOp jog(int32_t dx, int32_t dy, uint32_t speed_um_s, bool continuous);
  static MachineOp jog_stop();
  static MachineOp get_setting(uint8_t id);
  static MachineOp set_setting(uint8_t id, int32_t value);
  static MachineOp save_settings();
  static MachineOp abort_job();
};

enum class MachinePhase : uint8_t {
  kNotStarted,
  kConnecting,  // waiting for HELLO
  kQuerying,    // the first GET_STATUS (and CLEAR_FAULT when asked)
  kReady,       // connected, no operation running
  kCommanding,  // an operation's command sent, its answer awaited
  kWatching,    // the command accepted; STATUS polled until the motion (or save) is over
  kAborting,
  kFinished,
};

struct MachineOutcome {
  ExitCode code = ExitCode::kDone;
  std::string message;
  std::optional<NakReason> refusal;
  std::optional<FaultCode> fault;
  InternalFault internal_fault = InternalFault::kNone;
  uint8_t fault_detail = 0;
  bool motors_off_confirmed = false;
};

class MachineSession {
 public:
  // A HOME or MOVE_TO that the controller's link watchdog stopped is sent again this many times.
  static constexpr int kMaxLinkStopRetries = 3;

  MachineSession(const MachineOptions& options, LinkWriter& writer, SessionObserver& observer);

  void begin(TimePoint now);
  void on_bytes(std::span<const uint8_t> bytes, TimePoint now);
  void service(TimePoint now);
  TimePoint next_deadline() const;

  // Queues an operation; it runs once the ones before it are done.
  void enqueue(const MachineOp& op, TimePoint now);
  // Ends the session (kDone) once every queued operation is done (at once when idle).
  void close(TimePoint now);
  // Ctrl-C: ABORT whatever moves and wait for motors off (exit 130); a second one stops waiting.
  void request_abort(TimePoint now);
  void on_port_failed(const std::string& reason, TimePoint now);

  // Connected, nothing queued, nothing running: the caller may queue the next operation.
  bool idle() const;
  bool finished() const { return phase_ == MachinePhase::kFinished; }
  MachinePhase phase() const { return phase_; }
  bool jogging() const { return jog_active_; }  // a continuous jog is being refreshed
  const MachineOutcome& outcome() const { return outcome_; }
  const std::optional<HelloMsg>& hello() const { return hello_; }
  const std::optional<StatusMsg>& last_status() const { return last_status_; }
  std::optional<MachineGeometry> geometry() const;
  // The values the SETTING answers gave, by id (nullopt: not asked yet).
  std::optional<int32_t> setting(uint8_t id) const;
  uint8_t next_seq() const { return link_.next_seq(); }
  const SessionStats& stats() const { return stats_; }

 private:
  void receive_byte(uint8_t byte, TimePoint now);
  void handle_frame(uint8_t type, const uint8_t* body, size_t size, TimePoint now);
  void on_hello(const HelloMsg& hello, TimePoint now);
  void on_ack(const AckMsg& ack, TimePoint now);
  void on_nak(const NakMsg& nak, TimePoint now);
  void on_status(const StatusMsg& status, TimePoint now);
  void on_setting(const SettingMsg& setting, TimePoint now);
  void on_command_timeout(TimePoint now);

  void start_next(TimePoint now);
  void issue_op(TimePoint now);
  void op_accepted(const AckMsg& ack, TimePoint now);
  void op_done(TimePoint now);
  void watch_status(const StatusMsg& status, TimePoint now);
  void poll(TimePoint now);
  // Connected and not waiting for a settings command's answer: the host sends a frame at least
  // every poll_interval.
  bool keeps_link_alive() const;
  TimePoint keepalive_due() const;
  void refuse(const NakMsg& nak, MessageType type, TimePoint now);
  void retry_after_link_stop(TimePoint now);
  void fail(ExitCode code, const std::string& message);
  void fault_ending(const StatusMsg& status, const std::string& during);
  void finish(ExitCode code, const std::string& message);
  void notice(Severity severity, const char* kind, const std::string& text);
  std::string what_op() const;

  MachineOptions options_;
  SessionObserver& observer_;
  MachinePhase phase_ = MachinePhase::kNotStarted;
  SessionStats stats_;
  RttEstimator rtt_;
  Link link_;
  CommandChannel commands_;
  FrameDecoder decoder_;
  std::vector<uint8_t> rx_raw_;

  std::optional<HelloMsg> hello_;
  std::optional<StatusMsg> last_status_;
  std::vector<std::optional<int32_t>> settings_;
  ConnectWait wait_;
  bool clear_fault_ = false;

  std::deque<MachineOp> queue_;
  std::optional<MachineOp> op_;  // running
  bool closing_ = false;
  bool saw_motion_ = false;      // the watched operation's state was seen (HOMING, MOVING, ...)
  TimePoint next_poll_{};
  // A continuous jog being refreshed.
  bool jog_active_ = false;
  JogMsg jog_{};
  TimePoint next_refresh_{};
  int abort_requests_ = 0;
  int abort_reissues_ = 0;
  int link_stop_retries_ = 0;  // of the running operation
  MachineOutcome outcome_;
};

// What a refusal means, in words a user can act on ("not homed: run `sealsend home` first").
std::string refusal_text(MessageType command, NakReason reason,
                         const std::optional<StatusMsg>& status,
                         const std::optional<MachineGeometry>& geometry);

}  // namespace autoseal::sender

#endif  // AUTOSEAL_SENDER_MACHINE_SESSION_H
