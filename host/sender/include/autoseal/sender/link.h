// The host's end of the serial line for one session. It numbers frames (seq), writes each with a
// leading delimiter through the LinkWriter, counts them in SessionStats, and remembers per seq what
// the frame was, when it went and in which epoch (before or after START's ACK, which go-back-N
// generation), so an answer can find the frame it answers. It is not a protocol: what to send and
// what an answer means are the handshake's, the code stream's and the command channel's.
#ifndef AUTOSEAL_SENDER_LINK_H
#define AUTOSEAL_SENDER_LINK_H

#include <array>
#include <cstdint>
#include <span>
#include <stdexcept>
#include <vector>

#include "autoseal/frame.h"
#include "autoseal/messages.h"
#include "autoseal/sender/rtt_estimator.h"
#include "autoseal/sender/session_types.h"

namespace autoseal::sender {

// What the link knows about the last frame sent with one seq.
struct SentFrame {
  bool valid = false;          // a frame went out with this seq
  bool answered = false;       // an ACK or a NAK other than CORRUPT_FRAME named it
  bool retransmitted = false;  // sent again with the same seq (Karn: no RTT sample)
  bool in_job = false;         // sent after START was acknowledged
  MessageType type = MessageType::kHeartbeat;
  TimePoint sent;
  uint32_t generation = 0;     // the go-back-N generation it belongs to
};

// The tags every new frame gets. The code stream moves them on: it starts the job and rewinds.
struct FrameEpoch {
  bool in_job = false;
  uint32_t generation = 0;
};

class Link {
 public:
  Link(LinkWriter& writer, SessionObserver& observer, SessionStats& stats, uint8_t first_seq)
      : writer_(writer), observer_(observer), stats_(stats), next_seq_(first_seq) {}


  // Bytes that are not of the protocol (ConnectWait's bootloader question), written as they are.
  void write_raw(std::span<const uint8_t> bytes, TimePoint now);

  // Encodes, numbers and writes one message; returns its seq. With `keep`, the frame's bytes
  // (without the leading delimiter) are copied there for a later resend().
  template <typename Message>
  uint8_t send(const Message& message, TimePoint now, std::vector<uint8_t>* keep = nullptr) {
    uint8_t frame[kMaxWireFrameSize];
    const uint8_t seq = next_seq_++;
    const size_t size = encode_message(message, seq, frame, sizeof frame);
    if (size == 0) throw std::logic_error("sealsend tried to encode an invalid message");
    SentFrame& entry = sent_[seq];
    entry = SentFrame{};
    entry.valid = true;
    entry.in_job = epoch_.in_job;
    entry.type = Message::kType;
    entry.sent = now;
    entry.generation = epoch_.generation;
    if (keep != nullptr) keep->assign(frame, frame + size);
    write_frame(std::span<const uint8_t>(frame, size), static_cast<uint8_t>(Message::kType), seq, now);
    return seq;
  }

  // The same frame again with the same seq (a command's retry); it no longer gives RTT samples.
  void resend(std::span<const uint8_t> frame, MessageType type, uint8_t seq, TimePoint now);

  // An ACK named `seq`: the first answer to a frame sent once is a round-trip sample for `rtt`.
  void note_acked(uint8_t seq, TimePoint now, RttEstimator& rtt);
  // A NAK other than CORRUPT_FRAME named `seq`: answered, but no sample.
  void note_refused(uint8_t seq);

  const SentFrame& frame(uint8_t seq) const { return sent_[seq]; }
  FrameEpoch& epoch() { return epoch_; }
  const FrameEpoch& epoch() const { return epoch_; }
  TimePoint last_tx() const { return last_tx_; }
  // The seq the next frame gets: a later session on the same port continues from it, so the
  // controller never takes its first command for a repeat of this one's last.
  uint8_t next_seq() const { return next_seq_; }

 private:
  void write_frame(std::span<const uint8_t> frame, uint8_t type, uint8_t seq, TimePoint now);

  LinkWriter& writer_;
  SessionObserver& observer_;
  SessionStats& stats_;
  uint8_t next_seq_;
  std::array<SentFrame, 256> sent_{};
  FrameEpoch epoch_;
  TimePoint last_tx_{};
};

}  // namespace autoseal::sender

#endif  // AUTOSEAL_SENDER_LINK_H
