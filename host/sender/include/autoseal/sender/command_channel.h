// The stop-and-wait command channel: at most one command (GET_STATUS, START, PAUSE, RESUME, ABORT,
// CLEAR_FAULT, and the machine session's HOME, MOVE_TO, JOG and settings messages) waits for its answer at a time. It retries the same frame (same seq) at the RTO,
// but at least eight times within the command's window however far the RTO has backed off, gives
// up at the end of the window, takes the first answer naming the command and no later one, and
// reissues a command with a fresh seq and a fresh window. It is not the meaning of the commands:
// what an ACK's state means for the job, and what follows a give-up, are the session's and the
// handshake's.
#ifndef AUTOSEAL_SENDER_COMMAND_CHANNEL_H
#define AUTOSEAL_SENDER_COMMAND_CHANNEL_H

#include <cstdint>
#include <vector>

#include "autoseal/messages.h"
#include "autoseal/sender/link.h"
#include "autoseal/sender/rtt_estimator.h"
#include "autoseal/sender/session_types.h"

namespace autoseal::sender {

// Whether a command is answered by an ACK (GET_STATUS by a STATUS, GET_SETTING by a SETTING).
bool answered_by_ack(MessageType type);

class CommandChannel {
 public:
  // A command's window holds at least this many tries.
  static constexpr int kMinTries = 8;
  // After this many reissues of one command the controller is taken to be broken.
  static constexpr int kMaxReissues = 3;

  CommandChannel(Link& link, RttEstimator& rtt, SessionStats& stats)
      : link_(link), rtt_(rtt), stats_(stats) {}

  // Sends `message` and waits for its answer until `window` has passed. Replaces any command
  // still waiting.
  template <typename Message>
  void issue(const Message& message, TimePoint now, Duration window) {
    seq_ = link_.send(message, now, &frame_);
    active_ = true;
    type_ = Message::kType;
    window_ = window;
    deadline_ = now + retry_interval();
    give_up_ = now + window;
    reissues_ = 0;
  }
  // The last command again with a fresh seq and a fresh window of the same length: its ACK
  // showed the link works but the controller did not act (it took it for a repeat).
  template <typename Message>
  void reissue(const Message& message, TimePoint now) {
    const int reissues = reissues_;
    issue(message, now, window_);
    reissues_ = reissues + 1;
  }
  bool reissues_used_up() const { return reissues_ >= kMaxReissues; }

  // The same frame again now (a NAK(CORRUPT_FRAME) may have been about it).
  void retransmit(TimePoint now);
  // Stops waiting (the session moved on: a reset, a new phase, the end).
  void drop() { active_ = false; }

  // True once for the ACK that answers the waiting command; it stops waiting.
  bool take_ack(const AckMsg& ack);
  // True once for the NAK that refuses the waiting command; it stops waiting.
  bool take_refusal(const NakMsg& nak);

  enum class Due : uint8_t { kNothing, kRetried, kGaveUp };
  // Retries (backing the RTO off) when a retry is due; kGaveUp (and stops waiting) when the
  // window has passed.
  Due service(TimePoint now);
  // When service() has something to do; TimePoint::max() when no command waits.
  TimePoint next_deadline() const;

  bool active() const { return active_; }
  bool waiting_for(MessageType type) const { return active_ && type_ == type; }
  MessageType type() const { return type_; }  // the last command issued
  uint8_t seq() const { return seq_; }
  Duration window() const { return window_; }
  Duration retry_interval() const;

 private:
  bool names_command(uint8_t seq) const;

  Link& link_;
  RttEstimator& rtt_;
  SessionStats& stats_;
  bool active_ = false;
  MessageType type_ = MessageType::kGetStatus;
  uint8_t seq_ = 0;
  std::vector<uint8_t> frame_;  // the encoded frame, for retries
  TimePoint deadline_{};        // next retry
  TimePoint give_up_{};
  Duration window_{};           // from (re)issue to giving up
  int reissues_ = 0;
};

}  // namespace autoseal::sender

#endif  // AUTOSEAL_SENDER_COMMAND_CHANNEL_H
