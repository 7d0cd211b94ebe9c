// The command channel alone, on a real Link, with made-up time: retries at the right interval,
// at least eight tries in a window, the give-up at the window's end, one answer taken once,
// Karn's rule on retried commands, and a reissue's fresh seq and window.
#include "autoseal/sender/command_channel.h"

#include <gtest/gtest.h>

#include "part_fixture.h"

namespace autoseal::sender {
namespace {

using testing::ack_of;
using testing::at_ms;
using testing::nak_of;
using testing::Wired;
using std::chrono::milliseconds;
using Due = CommandChannel::Due;

struct Channel {
  Wired w{40};
  CommandChannel commands{w.link, w.rtt, w.stats};
  // Runs service() every millisecond of [from, to]; returns when it gave up (or -1).
  int64_t run(int64_t from, int64_t to) {
    for (int64_t ms = from; ms <= to; ++ms) {
      if (commands.service(at_ms(ms)) == Due::kGaveUp) return ms;
    }
    return -1;
  }
};

TEST(CommandChannel, RetriesTheSameFrameAtTheRtoAndBacksItOff) {
  Channel c;
  c.commands.issue(PauseMsg{}, at_ms(0), milliseconds(10000));
  ASSERT_EQ(c.w.wire.count(MessageType::kPause), 1u);
  const uint8_t seq = c.commands.seq();
  EXPECT_EQ(c.commands.service(at_ms(249)), Due::kNothing);
  EXPECT_EQ(c.commands.service(at_ms(250)), Due::kRetried);  // the initial RTO
  EXPECT_EQ(c.commands.next_deadline(), at_ms(250 + 500)) << "the RTO doubled";
  EXPECT_EQ(c.commands.service(at_ms(749)), Due::kNothing);
  EXPECT_EQ(c.commands.service(at_ms(750)), Due::kRetried);
  const auto sent = c.w.wire.of(MessageType::kPause);
  ASSERT_EQ(sent.size(), 3u);
  for (const auto& f : sent) EXPECT_EQ(f.seq, seq) << "a retry is the same frame, same seq";
  EXPECT_EQ(c.w.stats.command_retransmits, 2u);
}

TEST(CommandChannel, GetsAtLeastEightTriesAndGivesUpAtTheEndOfItsWindow) {
  for (const int64_t window : {2000, 10000}) {
    Channel c;
    c.commands.issue(ResumeMsg{}, at_ms(0), milliseconds(window));
    EXPECT_EQ(c.run(1, window - 1), -1) << "no give-up inside the window";
    EXPECT_EQ(c.commands.service(at_ms(window)), Due::kGaveUp);
    EXPECT_FALSE(c.commands.active());
    EXPECT_GE(c.w.wire.count(MessageType::kResume), static_cast<size_t>(CommandChannel::kMinTries))
        << "window " << window << " ms";
    EXPECT_EQ(c.commands.next_deadline(), TimePoint::max());
  }
}

TEST(CommandChannel, AShortWindowRetriesAtAnEighthOfItWhateverTheRto) {
  Channel c;
  for (int i = 0; i < 3; ++i) c.w.rtt.back_off();  // a lossy line: RTO at its 1 s maximum
  c.commands.issue(AbortMsg{}, at_ms(0), milliseconds(1000));
  EXPECT_EQ(c.commands.retry_interval(), milliseconds(125));
  EXPECT_EQ(c.run(1, 999), -1);
  EXPECT_EQ(c.w.wire.count(MessageType::kAbort), 8u);  // at 0, 125, ..., 875
}

TEST(CommandChannel, TakesTheFirstAnswerOnceAndARepeatedAckNotAgain) {
  Channel c;
  c.commands.issue(StartMsg{0, 100, 0, 0}, at_ms(0), milliseconds(10000));
  const AckMsg ack = ack_of(c.commands.seq(), ControllerState::kRunning, 0, 0, 100);
  c.w.link.note_acked(ack.acked_seq, at_ms(40), c.w.rtt);
  EXPECT_TRUE(c.commands.take_ack(ack));
  EXPECT_FALSE(c.commands.active());
  c.w.link.note_acked(ack.acked_seq, at_ms(60), c.w.rtt);  // the controller answers a duplicate
  EXPECT_FALSE(c.commands.take_ack(ack));
  EXPECT_EQ(c.w.rtt.samples(), 1u) << "one RTT sample for one command";
  EXPECT_EQ(c.w.rtt.srtt(), milliseconds(40));
}

TEST(CommandChannel, ARetriedCommandGivesNoRttSample) {
  Channel c;
  c.commands.issue(PauseMsg{}, at_ms(0), milliseconds(10000));
  ASSERT_EQ(c.commands.service(at_ms(250)), Due::kRetried);
  const AckMsg ack = ack_of(c.commands.seq(), ControllerState::kHold, 0, 0, 0);
  c.w.link.note_acked(ack.acked_seq, at_ms(260), c.w.rtt);  // the first try's or the retry's?
  EXPECT_TRUE(c.commands.take_ack(ack));
  EXPECT_EQ(c.w.rtt.samples(), 0u) << "Karn's rule";
}

TEST(CommandChannel, OnlyTheAnswerNamingTheWaitingCommandCounts) {
  Channel c;
  c.commands.issue(PauseMsg{}, at_ms(0), milliseconds(2000));
  const uint8_t seq = c.commands.seq();
  EXPECT_FALSE(c.commands.take_ack(ack_of(static_cast<uint8_t>(seq + 1), ControllerState::kHold, 0, 0, 0)));
  EXPECT_FALSE(c.commands.take_refusal(nak_of(static_cast<uint8_t>(seq - 1), NakReason::kBadState, 0)));
  EXPECT_TRUE(c.commands.active());
  EXPECT_TRUE(c.commands.take_refusal(nak_of(seq, NakReason::kBadState, 0)));
  EXPECT_FALSE(c.commands.active());
  // GET_STATUS is answered by a STATUS, never by an ACK.
  c.commands.issue(GetStatusMsg{}, at_ms(10), milliseconds(2000));
  EXPECT_FALSE(c.commands.take_ack(ack_of(c.commands.seq(), ControllerState::kIdle, 0, 0, 0)));
  EXPECT_TRUE(c.commands.waiting_for(MessageType::kGetStatus));
}

TEST(CommandChannel, AReissueHasAFreshSeqAndAFreshWindowAndStopsAfterThree) {
  Channel c;
  c.commands.issue(ResumeMsg{}, at_ms(0), milliseconds(2000));
  const uint8_t first = c.commands.seq();
  ASSERT_TRUE(c.commands.take_ack(ack_of(first, ControllerState::kHold, 0, 0, 0)));
  c.commands.reissue(ResumeMsg{}, at_ms(1500));
  EXPECT_NE(c.commands.seq(), first);
  EXPECT_TRUE(c.commands.active());
  EXPECT_EQ(c.run(1501, 3499), -1) << "the old window's end passed without a give-up";
  EXPECT_EQ(c.commands.service(at_ms(3500)), Due::kGaveUp);
  EXPECT_FALSE(c.commands.reissues_used_up());
  c.commands.reissue(ResumeMsg{}, at_ms(3600));
  c.commands.reissue(ResumeMsg{}, at_ms(3700));
  EXPECT_TRUE(c.commands.reissues_used_up());
  c.commands.issue(ResumeMsg{}, at_ms(3800), milliseconds(2000));
  EXPECT_FALSE(c.commands.reissues_used_up()) << "a new command starts with no reissues";
}

TEST(CommandChannel, ANewCommandReplacesTheWaitingOne) {
  Channel c;
  c.commands.issue(PauseMsg{}, at_ms(0), milliseconds(2000));
  const uint8_t pause = c.commands.seq();
  c.commands.issue(AbortMsg{}, at_ms(10), milliseconds(1000));
  EXPECT_FALSE(c.commands.take_ack(ack_of(pause, ControllerState::kHold, 0, 0, 0)));
  EXPECT_EQ(c.commands.service(at_ms(1010)), Due::kGaveUp) << "the ABORT's window";
}

}  // namespace
}  // namespace autoseal::sender
