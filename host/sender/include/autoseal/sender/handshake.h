// The handshake: everything between opening the port and the job's first code. The wait for
// HELLO, silent for connect_probe_after (kConnectProbeAfter: a Mega the open reset is still in its
// bootloader), then with CONNECT probes (every connect_probe_interval
// until connect_timeout), the protocol-version and step-geometry checks, GET_STATUS, CLEAR_FAULT
// of a latched fault when asked, ABORT of a job an earlier run left behind, and START until its
// ACK shows the job running (or a STATUS shows our own START's job held untouched). It is not the
// job: once it reports kStarted the code stream and the session take over, and a reset after START
// is theirs to notice. Each event returns a Step saying what the handshake came to.
#ifndef AUTOSEAL_SENDER_HANDSHAKE_H
#define AUTOSEAL_SENDER_HANDSHAKE_H

#include <cstdint>
#include <optional>

#include "autoseal/messages.h"
#include "autoseal/sender/command_channel.h"
#include "autoseal/sender/connect_wait.h"
#include "autoseal/sender/link.h"
#include "autoseal/sender/session_types.h"
#include "autoseal/sender/verdict.h"

namespace autoseal::sender {

struct HandshakeStep {
  enum class Kind : uint8_t {
    kWaiting,    // nothing decided yet
    kConnected,  // a HELLO passed the checks; GET_STATUS is on its way
    kStarted,    // the job runs (or holds, untouched): next_index, credit, held
    kEnded,      // the session ends before the job: ending
    kReissue,    // START's ACK showed no effect: send it again with a fresh seq
    kNotMine,    // not an answer the handshake deals with
  };
  Kind kind = Kind::kWaiting;
  uint32_t next_index = 0;
  uint32_t credit = 0;
  bool held = false;  // the controller holds the job (its watchdog): it needs a RESUME
  Ending ending;
};

class Handshake {
 public:
  // `phase` is the session's: the handshake moves it through kConnecting .. kStarting.
  Handshake(const Job& job, const SessionOptions& options, Phase& phase, Link& link,
            CommandChannel& commands, Verdict& verdict, SessionObserver& observer);

  // Right after the port opened: the connect timers (nothing is sent before the first probe).
  void begin(TimePoint now);
  // While connecting: a CONNECT probe when due, the end when no HELLO came in time.
  HandshakeStep service(TimePoint now);
  // While connecting: the next probe or the connect timeout.
  TimePoint next_deadline() const;
  // The bytes received while connecting (what answered, if not the controller).
  void on_raw_bytes(std::span<const uint8_t> bytes) { wait_.feed(bytes); }

  // A HELLO of a new session before START went out.
  HandshakeStep on_hello(const HelloMsg& hello, TimePoint now);
  // The STATUS answering the handshake's GET_STATUS.
  HandshakeStep on_status(const StatusMsg& status, TimePoint now);
  // The ACKs of the handshake's commands (ABORT only once it confirmed the motors off).
  HandshakeStep on_start_acked(const AckMsg& ack, TimePoint now);
  HandshakeStep on_stale_job_aborted(const AckMsg& ack, TimePoint now);
  HandshakeStep on_clear_fault_acked(const AckMsg& ack, TimePoint now);
  // A NAK refusing `type`: START refused as NOT_HOMED, NOT_AT_START or OUTSIDE_TRAVEL (the
  // run ends, named), START or CLEAR_FAULT refused in BAD_STATE; kNotMine otherwise.
  HandshakeStep on_refused(MessageType type, const NakMsg& nak, TimePoint now);
  // The handshake's command `name` went unanswered for its whole window.
  HandshakeStep on_gave_up(const char* name) const;

  StartMsg start_message() const {
    return StartMsg{job_.first_index, end_, job_.start_x_steps, job_.start_y_steps};
  }
  bool start_sent() const { return start_sent_; }
  uint32_t session_id() const { return session_id_; }  // 0 before the first HELLO
  const std::optional<HelloMsg>& hello() const { return hello_; }

 private:
  void query(TimePoint now);
  void send_start(TimePoint now);
  bool holds_our_job_untouched(const StatusMsg& status) const;
  void notice(Severity severity, const char* kind, const std::string& text);

  const Job job_;
  const SessionOptions& options_;
  const uint32_t end_;
  Phase& phase_;
  Link& link_;
  CommandChannel& commands_;
  Verdict& verdict_;
  SessionObserver& observer_;

  bool clear_fault_;  // CLEAR_FAULT still allowed (once)
  std::optional<HelloMsg> hello_;
  uint32_t session_id_ = 0;
  ConnectWait wait_;
  bool start_sent_ = false;
  int start_refusals_ = 0;
};

}  // namespace autoseal::sender

#endif  // AUTOSEAL_SENDER_HANDSHAKE_H
