// The host's end of the serial line: frame numbering, writing and the per-seq record (link.h).
#include "autoseal/sender/link.h"

#include <algorithm>
#include <chrono>

namespace autoseal::sender {

void Link::write_raw(std::span<const uint8_t> bytes, TimePoint now) {
  writer_.write(bytes);
  stats_.tx_bytes += bytes.size();
  last_tx_ = now;
}

void Link::write_frame(std::span<const uint8_t> frame, uint8_t type, uint8_t seq, TimePoint now) {
  // A leading delimiter ends whatever line noise the controller's decoder holds, so a garbage
  // burst on an idle line costs nothing instead of the frame after it (docs/protocol.md, "Host
  // behaviour").
  uint8_t buffer[kMaxWireFrameSize + 1];
  buffer[0] = kFrameDelimiter;
  std::copy(frame.begin(), frame.end(), buffer + 1);
  const std::span<const uint8_t> wire(buffer, frame.size() + 1);
  writer_.write(wire);
  stats_.tx_bytes += wire.size();
  ++stats_.tx_frames;
  ++stats_.tx_by_type[type & 0x0F];
  if (type == static_cast<uint8_t>(MessageType::kCodes)) stats_.tx_code_bytes += wire.size();
  if (type == static_cast<uint8_t>(MessageType::kHeartbeat)) stats_.tx_heartbeat_bytes += wire.size();
  last_tx_ = now;
  observer_.on_frame_sent(type, seq, wire);
}

void Link::resend(std::span<const uint8_t> frame, MessageType type, uint8_t seq, TimePoint now) {
  static constexpr uint8_t kFlush[1] = {kFrameDelimiter};
  writer_.write(kFlush);
  writer_.write(frame);
  stats_.tx_bytes += frame.size() + 1;
  ++stats_.tx_frames;
  ++stats_.tx_by_type[static_cast<uint8_t>(type) & 0x0F];
  last_tx_ = now;
  sent_[seq].retransmitted = true;
  observer_.on_frame_sent(static_cast<uint8_t>(type), seq, frame);
}

void Link::note_acked(uint8_t seq, TimePoint now, RttEstimator& rtt) {
  SentFrame& frame = sent_[seq];
  if (!frame.valid) return;
  if (!frame.answered && !frame.retransmitted) {
    rtt.add_sample(std::chrono::duration_cast<Duration>(now - frame.sent));
  }
  frame.answered = true;
}

void Link::note_refused(uint8_t seq) {
  if (sent_[seq].valid) sent_[seq].answered = true;
}

}  // namespace autoseal::sender
