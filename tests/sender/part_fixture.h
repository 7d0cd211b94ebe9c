// For the sender parts' unit tests: a LinkWriter that decodes every frame a part writes, made-up
// time, an observer that keeps the notices, and the controller's answers written by hand. The
// parts run for real on a real Link; only the controller is played by the test.
#pragma once

#include <chrono>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "autoseal/frame.h"
#include "autoseal/messages.h"
#include "autoseal/sender/link.h"
#include "autoseal/sender/rtt_estimator.h"
#include "autoseal/sender/session_types.h"

namespace autoseal::sender::testing {

constexpr uint32_t kSession = 0x5EA15EA1;

inline TimePoint at_ms(int64_t ms) { return TimePoint{} + std::chrono::milliseconds(ms); }

struct WrittenFrame {
  MessageType type;
  uint8_t seq;
  std::vector<uint8_t> body;
};

// Decodes what the part wrote, frame by frame; counts the lone delimiters (flushes) and keeps the
// writes that are not frames (raw: the bootloader question) too.
class WireLog : public LinkWriter {
 public:
  void write(std::span<const uint8_t> bytes) override {
    ++writes;
    if (bytes.size() == 1 && bytes[0] == kFrameDelimiter) ++flushes;
    if (!bytes.empty() && bytes[0] != kFrameDelimiter) raw.emplace_back(bytes.begin(), bytes.end());
    for (const uint8_t b : bytes) {
      if (decoder_.push(b) == FrameStatus::kFrame) {
        frames.push_back({static_cast<MessageType>(decoder_.type()), decoder_.seq(),
                          std::vector<uint8_t>(decoder_.body(), decoder_.body() + decoder_.body_size())});
      }
    }
  }
  size_t count(MessageType type) const {
    size_t n = 0;
    for (const auto& f : frames) n += f.type == type ? 1 : 0;
    return n;
  }
  std::vector<WrittenFrame> of(MessageType type) const {
    std::vector<WrittenFrame> out;
    for (const auto& f : frames) {
      if (f.type == type) out.push_back(f);
    }
    return out;
  }
  // The CODES frames as written: (seq, first index, count).
  struct Codes {
    uint8_t seq;
    uint32_t first;
    uint32_t count;
  };
  std::vector<Codes> codes() const {
    std::vector<Codes> out;
    for (const auto& f : of(MessageType::kCodes)) {
      CodesMsg m{};
      if (decode_message(static_cast<uint8_t>(MessageType::kCodes), f.body.data(), f.body.size(), &m) ==
          DecodeResult::kOk) {
        out.push_back({f.seq, m.first_index, m.count});
      }
    }
    return out;
  }
  std::vector<WrittenFrame> frames;
  int writes = 0;
  int flushes = 0;
  std::vector<std::vector<uint8_t>> raw;

 private:
  FrameDecoder decoder_;
};

class NoticeLog : public SessionObserver {
 public:
  void on_notice(Severity, const char* kind, const std::string& text) override {
    kinds.emplace_back(kind);
    texts.push_back(text);
  }
  bool saw(const std::string& kind) const {
    for (const auto& k : kinds) {
      if (k == kind) return true;
    }
    return false;
  }
  std::vector<std::string> kinds;
  std::vector<std::string> texts;
};

// The link and what it writes into, as the session wires them.
struct Wired {
  explicit Wired(uint8_t first_seq = 0) : link(wire, notices, stats, first_seq) {}
  WireLog wire;
  NoticeLog notices;
  SessionStats stats;
  RttEstimator rtt{std::chrono::milliseconds(250), std::chrono::milliseconds(50),
                   std::chrono::milliseconds(1000)};
  Link link;
};

inline AckMsg ack_of(uint8_t seq, ControllerState state, uint32_t next, uint32_t done,
                     uint16_t credit) {
  return AckMsg{.session_id = kSession, .acked_seq = seq, .state = state, .next_index = next,
                .done_index = done, .credit = credit};
}

inline NakMsg nak_of(uint8_t seq, NakReason reason, uint32_t next) {
  return NakMsg{.session_id = kSession, .rejected_seq = seq, .reason = reason, .next_index = next};
}

inline HelloMsg hello_of(uint16_t step_um = 1250, uint16_t queue = 512, uint8_t max_codes = 60) {
  HelloMsg h{};
  h.protocol_version = kProtocolVersion;
  h.session_id = kSession;
  h.queue_capacity = queue;
  h.counts_per_step = 480;
  h.step_um = step_um;
  h.max_codes_per_frame = max_codes;
  h.reset_cause = ResetCause::kPowerOn;
  return h;
}

inline StatusMsg status_of(ControllerState state, uint32_t done = 0, uint32_t next = 0,
                           uint32_t end = 0) {
  StatusMsg s{};
  s.session_id = kSession;
  s.state = state;
  s.done_index = done;
  s.next_index = next;
  s.end_index = end;
  return s;
}

}  // namespace autoseal::sender::testing
