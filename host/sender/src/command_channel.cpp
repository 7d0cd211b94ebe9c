// The stop-and-wait command channel (command_channel.h).
#include "autoseal/sender/command_channel.h"

#include <algorithm>

namespace autoseal::sender {

bool answered_by_ack(MessageType type) {
  return type == MessageType::kStart || type == MessageType::kPause ||
         type == MessageType::kResume || type == MessageType::kAbort ||
         type == MessageType::kClearFault || type == MessageType::kHome ||
         type == MessageType::kMoveTo || type == MessageType::kJog ||
         type == MessageType::kSetSetting || type == MessageType::kSaveSettings;
}

void CommandChannel::retransmit(TimePoint now) {
  link_.resend(frame_, type_, seq_, now);
  ++stats_.command_retransmits;
  deadline_ = now + retry_interval();
}

// However far the RTO has backed off on a lossy line, a command gets at least eight tries before
// it is given up (a command frame is 8 to 16 bytes: retrying is cheap).
Duration CommandChannel::retry_interval() const {
  return std::min<Duration>(rtt_.rto(), window_ / kMinTries);
}

bool CommandChannel::names_command(uint8_t seq) const {
  const SentFrame& frame = link_.frame(seq);
  return active_ && seq == seq_ && frame.valid && frame.type == type_;
}

bool CommandChannel::take_ack(const AckMsg& ack) {
  if (!names_command(ack.acked_seq) || !answered_by_ack(type_)) return false;
  active_ = false;
  return true;
}

bool CommandChannel::take_refusal(const NakMsg& nak) {
  if (!names_command(nak.rejected_seq)) return false;
  active_ = false;
  return true;
}

CommandChannel::Due CommandChannel::service(TimePoint now) {
  if (!active_) return Due::kNothing;
  if (now >= give_up_) {
    active_ = false;
    return Due::kGaveUp;
  }
  if (now >= deadline_) {
    rtt_.back_off();
    retransmit(now);
    return Due::kRetried;
  }
  return Due::kNothing;
}

TimePoint CommandChannel::next_deadline() const {
  return active_ ? std::min(deadline_, give_up_) : TimePoint::max();
}

}  // namespace autoseal::sender
