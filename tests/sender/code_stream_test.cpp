// The code stream alone, on a real Link, with the controller's ACKs and NAKs scripted by hand
// and made-up time: credit, in-flight limit, cumulative ACKs, go-back-N, the retransmission
// timeout and its back-off, the frame-size adaptation.
#include "autoseal/sender/code_stream.h"

#include <gtest/gtest.h>

#include <set>

#include "part_fixture.h"

namespace autoseal::sender {
namespace {

using testing::ack_of;
using testing::at_ms;
using testing::hello_of;
using testing::nak_of;
using testing::Wired;
using std::chrono::milliseconds;

std::vector<DirectionCode> codes_of(size_t n) {
  std::vector<DirectionCode> codes;
  for (size_t i = 0; i < n; ++i) codes.push_back(direction_code_from_value(static_cast<uint8_t>(i % 9)));
  return codes;
}

// A stream of `n` codes with 10-code frames, started at t = 0 with `credit`.
struct Streaming {
  explicit Streaming(size_t n = 400, uint16_t credit = 500, size_t max_frames = 64)
      : codes(codes_of(n)) {
    options.max_frames_in_flight = max_frames;
    stream.fit_frames(hello_of(1250, 512, 10));
    stream.start(0, credit, at_ms(0));
  }
  // The ACK of the k-th CODES frame written, with the controller's indices.
  AckMsg ack_frame(size_t k, uint32_t next, uint32_t done, uint16_t credit) {
    return ack_of(w.wire.codes().at(k).seq, ControllerState::kRunning, next, done, credit);
  }
  void deliver(const AckMsg& ack, int64_t ms) {
    stream.note_indices(ack.next_index, ack.done_index, at_ms(ms));
    stream.on_ack(ack, w.link.frame(ack.acked_seq), at_ms(ms));
  }
  void refuse(const NakMsg& nak, int64_t ms) { stream.on_nak(nak, w.link.frame(nak.rejected_seq), at_ms(ms)); }

  Wired w;
  SessionOptions options;
  std::vector<DirectionCode> codes;
  CodeStream stream{Job{codes, 0, 1.25}, options, w.link, w.rtt, w.stats, w.notices};
};

TEST(CodeStream, SendsFullFramesInOrderUpToTheInFlightLimit) {
  Streaming s(400, 500, 3);
  s.stream.send_frames(at_ms(0));
  const auto sent = s.w.wire.codes();
  ASSERT_EQ(sent.size(), 3u);
  for (size_t k = 0; k < sent.size(); ++k) {
    EXPECT_EQ(sent[k].first, 10 * k);
    EXPECT_EQ(sent[k].count, 10u);
  }
  EXPECT_EQ(s.stream.next_to_send(), 30u);
  EXPECT_EQ(s.stream.frames_in_flight(), 3u);
}

TEST(CodeStream, NeverSendsBeyondTheCredit) {
  Streaming s(400, 25);
  s.stream.send_frames(at_ms(0));
  // Two full frames fit; the third would be partial while 20 codes are still queued: it waits.
  EXPECT_EQ(s.w.wire.codes().size(), 2u);
  EXPECT_EQ(s.stream.next_to_send(), 20u);
  EXPECT_LE(s.stream.next_to_send(), s.stream.window_end());
  // More credit with the ACK: exactly up to the new window.
  s.deliver(s.ack_frame(1, 20, 0, 12), 10);  // window 32
  s.stream.send_frames(at_ms(10));
  EXPECT_EQ(s.stream.window_end(), 32u);
  EXPECT_LE(s.stream.next_to_send(), 32u);
}

TEST(CodeStream, APartialFrameGoesOutOnlyWhenTheQueueRunsLow) {
  Streaming s(400, 25);
  s.stream.send_frames(at_ms(0));
  ASSERT_EQ(s.stream.next_to_send(), 20u);
  s.deliver(s.ack_frame(1, 20, 15, 5), 50);  // 5 codes queued, below the low water of 10
  s.stream.send_frames(at_ms(50));
  const auto sent = s.w.wire.codes();
  ASSERT_EQ(sent.size(), 3u);
  EXPECT_EQ(sent[2].first, 20u);
  EXPECT_EQ(sent[2].count, 5u);
}

TEST(CodeStream, ACumulativeAckAdvancesAndFreesEveryFrameBelowIt) {
  Streaming s;
  s.stream.send_frames(at_ms(0));
  ASSERT_GE(s.w.wire.codes().size(), 4u);
  const size_t before = s.stream.frames_in_flight();
  s.deliver(s.ack_frame(2, 30, 5, 170), 20);  // the third frame's ACK covers the first three
  EXPECT_EQ(s.stream.acked_index(), 30u);
  EXPECT_EQ(s.stream.done_index(), 5u);
  EXPECT_EQ(s.stream.frames_in_flight(), before - 3);
  EXPECT_EQ(s.stream.window_end(), 200u);  // next_index + credit
  EXPECT_EQ(s.w.stats.rewinds, 0u);
  s.deliver(s.ack_frame(3, 40, 5, 1000), 21);
  EXPECT_EQ(s.stream.window_end(), 400u) << "never beyond the job's end";
}

TEST(CodeStream, NakGapRewindsToTheFirstUnacknowledgedIndexOnce) {
  Streaming s;
  s.stream.send_frames(at_ms(0));
  const auto first_round = s.w.wire.codes();
  s.deliver(s.ack_frame(0, 10, 0, 490), 10);
  // The second frame was lost: the third arrives out of order.
  s.refuse(nak_of(first_round.at(2).seq, NakReason::kGap, 10), 12);
  EXPECT_EQ(s.w.stats.rewinds, 1u);
  EXPECT_EQ(s.stream.next_to_send(), 10u);
  EXPECT_EQ(s.stream.frames_in_flight(), 0u);
  // The fourth frame's NAK, sent before our rewind reached the controller, is stale.
  s.refuse(nak_of(first_round.at(3).seq, NakReason::kGap, 10), 13);
  EXPECT_EQ(s.w.stats.rewinds, 1u);
  EXPECT_EQ(s.w.stats.stale_answers, 1u);
  s.stream.send_frames(at_ms(14));
  const auto all = s.w.wire.codes();
  ASSERT_GT(all.size(), first_round.size());
  EXPECT_EQ(all[first_round.size()].first, 10u);  // go back N: from index 10 on
  EXPECT_GT(s.w.stats.code_frames_retransmitted, 0u);
  // Every frame has its own seq: an ACK always names one transmission (Karn's rule holds by
  // construction for CODES; commands resent with the same seq are the channel's).
  std::set<uint8_t> seqs;
  for (const auto& c : all) seqs.insert(c.seq);
  EXPECT_EQ(seqs.size(), all.size());
}

TEST(CodeStream, NakQueueFullClosesTheWindowUntilNewCredit) {
  Streaming s;
  s.stream.send_frames(at_ms(0));
  const auto sent = s.w.wire.codes();
  s.deliver(s.ack_frame(0, 10, 0, 490), 5);
  s.refuse(nak_of(sent.at(1).seq, NakReason::kQueueFull, 10), 6);
  EXPECT_EQ(s.stream.window_end(), 10u);
  const size_t written = s.w.wire.codes().size();
  s.stream.send_frames(at_ms(7));
  EXPECT_EQ(s.w.wire.codes().size(), written) << "nothing may go out without credit";
}

TEST(CodeStream, APartlyQueuedFrameIsSentAgainFromWhereTheQueueStopped) {
  Streaming s;
  s.stream.send_frames(at_ms(0));
  s.deliver(s.ack_frame(1, 14, 0, 4), 5);  // of the second frame [10, 20) only 10..13 fit
  EXPECT_EQ(s.w.stats.rewinds, 1u);
  EXPECT_EQ(s.stream.next_to_send(), 14u);
}

TEST(CodeStream, TheTimeoutRewindsOnceAndBacksOffUntilNewDataIsAcked) {
  Streaming s;
  s.stream.send_frames(at_ms(0));
  EXPECT_EQ(s.stream.rto_deadline(), at_ms(250));  // the initial RTO after the oldest frame
  s.stream.on_timeout(at_ms(250));
  EXPECT_EQ(s.w.stats.timeouts, 1u);
  EXPECT_EQ(s.w.stats.rewinds, 1u);
  EXPECT_EQ(s.stream.next_to_send(), 0u);
  EXPECT_EQ(s.stream.rto_deadline(), TimePoint::max()) << "nothing in flight after the rewind";
  s.stream.send_frames(at_ms(250));
  EXPECT_EQ(s.stream.rto_deadline(), at_ms(250 + 500)) << "twice the RTO after one expiry";
  s.stream.on_timeout(at_ms(750));
  s.stream.send_frames(at_ms(750));
  EXPECT_EQ(s.stream.rto_deadline(), at_ms(750 + 1000)) << "doubled again, to max_rto";
  s.deliver(s.ack_frame(s.w.wire.codes().size() - 1, 10, 0, 490), 800);
  EXPECT_EQ(s.w.rtt.rto(), milliseconds(250)) << "new data acknowledged: the back-off ends";
}

TEST(CodeStream, ShrinksFramesWhileTheyAreLostAndGrowsThemBack) {
  Streaming s(100000, 60000);
  s.stream.fit_frames(hello_of(1250, 4096, 200));
  ASSERT_EQ(s.stream.frame_codes(), 200u);
  int64_t t = 0;
  for (int i = 0; i < 6; ++i) {  // six losses in a row
    s.stream.send_frames(at_ms(t));
    s.stream.on_timeout(at_ms(t += 250));
  }
  EXPECT_EQ(s.stream.frame_codes(), 100u);
  EXPECT_EQ(s.w.stats.min_frame_codes, 100u);
  for (int i = 0; i < 60; ++i) {
    s.stream.send_frames(at_ms(t));
    s.stream.on_timeout(at_ms(t += 250));
  }
  EXPECT_EQ(s.stream.frame_codes(), CodeStream::kSmallestFrame) << "never below the smallest frame";
  // A clean line: every frame delivered.
  for (int i = 0; i < 200 && s.stream.frame_codes() < 200; ++i) {
    s.stream.send_frames(at_ms(t));
    const uint32_t next = s.stream.next_to_send();
    s.stream.note_indices(next, next, at_ms(t += 10));
  }
  EXPECT_EQ(s.stream.frame_codes(), 200u) << "back to the most HELLO allows";
}

TEST(CodeStream, AnAckOfAFrameARewindReplacedMovesIndicesButRewindsNothing) {
  Streaming s;
  s.stream.send_frames(at_ms(0));
  const auto old = s.w.wire.codes();
  s.stream.on_timeout(at_ms(250));
  ASSERT_EQ(s.w.stats.rewinds, 1u);
  // The old second frame's ACK, queued partly: from an old generation, so no second rewind.
  s.deliver(ack_of(old.at(1).seq, ControllerState::kRunning, 14, 0, 4), 251);
  EXPECT_EQ(s.w.stats.rewinds, 1u);
  EXPECT_EQ(s.stream.acked_index(), 14u);
  EXPECT_EQ(s.stream.next_to_send(), 14u);
}

TEST(CodeStream, NakCorruptRewindsOnceUntilAFrameOfTheNewGenerationIsAnswered) {
  Streaming s;
  s.stream.send_frames(at_ms(0));
  const auto old = s.w.wire.codes();
  s.refuse(nak_of(0, NakReason::kCorruptFrame, 0), 5);  // some frame arrived broken
  ASSERT_EQ(s.w.stats.rewinds, 1u);
  s.stream.send_frames(at_ms(6));
  const auto resent = s.w.wire.codes();
  // The rest of the old generation's frames are broken too (they followed the lost one): an
  // ACK of an old frame says nothing about the new ones, so its NAKs do not rewind again.
  s.deliver(ack_of(old.at(0).seq, ControllerState::kRunning, 0, 0, 500), 7);
  s.refuse(nak_of(0, NakReason::kCorruptFrame, 0), 8);
  EXPECT_EQ(s.w.stats.rewinds, 1u);
  EXPECT_EQ(s.w.stats.stale_answers, 1u);
  // Once a frame sent after the rewind is answered, a NAK(CORRUPT_FRAME) rewinds again.
  s.deliver(ack_of(resent.at(old.size()).seq, ControllerState::kRunning, 10, 0, 490), 9);
  s.refuse(nak_of(0, NakReason::kCorruptFrame, 10), 10);
  EXPECT_EQ(s.w.stats.rewinds, 2u);
  EXPECT_EQ(s.stream.next_to_send(), 10u);
}

}  // namespace
}  // namespace autoseal::sender
