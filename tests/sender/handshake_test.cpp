// The handshake alone, on a real Link and command channel, with the controller's HELLO, STATUS,
// ACKs and NAKs scripted by hand and made-up time: the silence and the CONNECT probes, the
// version and step checks, a fault at connect, a stale job aborted before START, START's answers.
#include "autoseal/sender/handshake.h"

#include <gtest/gtest.h>

#include "part_fixture.h"

namespace autoseal::sender {
namespace {

using testing::ack_of;
using testing::at_ms;
using testing::hello_of;
using testing::nak_of;
using testing::status_of;
using testing::Wired;
using Kind = HandshakeStep::Kind;

struct Shaking {
  explicit Shaking(std::optional<double> step_mm = 1.25, SessionOptions o = {})
      : options(o), codes(300, DirectionCode::kEast), job{codes, 100, step_mm} {}
  // A HELLO that passes, and the GET_STATUS it brings.
  void connect() {
    shake.begin(at_ms(0));
    ASSERT_EQ(shake.on_hello(hello_of(), at_ms(5)).kind, Kind::kConnected);
    ASSERT_TRUE(commands.waiting_for(MessageType::kGetStatus));
  }
  AckMsg ack_waiting(ControllerState state, uint32_t next, uint32_t done, uint16_t credit = 0) {
    return ack_of(commands.seq(), state, next, done, credit);
  }

  Wired w;
  SessionOptions options;
  std::vector<DirectionCode> codes;
  Job job;
  Phase phase = Phase::kNotStarted;
  CommandChannel commands{w.link, w.rtt, w.stats};
  Verdict verdict;
  Handshake shake{job, options, phase, w.link, commands, verdict, w.notices};
};

TEST(Handshake, SaysNothingForASecondThenProbesWithConnectUntilTheTimeout) {
  Shaking s;
  s.shake.begin(at_ms(0));
  EXPECT_EQ(s.phase, Phase::kConnecting);
  // Not a byte before the first probe: a Mega the open reset is in its bootloader for 836 ms,
  // and a byte then would keep it there (tests/hil/flash_hil_test.cpp).
  EXPECT_EQ(s.w.wire.flushes, 0);
  EXPECT_TRUE(s.w.wire.frames.empty());
  EXPECT_GT(kConnectProbeAfter, std::chrono::milliseconds(836));
  std::vector<int64_t> probes;
  HandshakeStep step;
  int64_t ms = 0;
  for (; ms <= 5000 && step.kind == Kind::kWaiting; ++ms) {
    const size_t before = s.w.wire.count(MessageType::kConnect);
    step = s.shake.service(at_ms(ms));
    if (s.w.wire.count(MessageType::kConnect) > before) probes.push_back(ms);
  }
  EXPECT_EQ(probes, (std::vector<int64_t>{1000, 1250, 1500, 1750, 2000, 2250, 2500, 2750}));
  ASSERT_EQ(step.kind, Kind::kEnded);
  EXPECT_EQ(ms - 1, 3550) << "no HELLO for connect_timeout, 500 ms of quiet line after the last "
                             "CONNECT, then 300 ms for a bootloader's answer";
  ASSERT_EQ(s.w.wire.raw.size(), 1u) << "the bootloader question, once";
  const auto question = bootloader_question();
  EXPECT_EQ(s.w.wire.raw[0], std::vector<uint8_t>(question.begin(), question.end()));
  EXPECT_EQ(step.ending.code, ExitCode::kPortError);
  EXPECT_NE(step.ending.message.find("no controller answered"), std::string::npos);
}

TEST(Handshake, RefusesAnotherProtocolVersionAndSendsNothing) {
  Shaking s;
  s.shake.begin(at_ms(0));
  HelloMsg hello = hello_of();
  hello.protocol_version = static_cast<uint8_t>(kProtocolVersion + 1);
  const HandshakeStep step = s.shake.on_hello(hello, at_ms(5));
  ASSERT_EQ(step.kind, Kind::kEnded);
  EXPECT_EQ(step.ending.code, ExitCode::kPortError);
  EXPECT_NE(step.ending.message.find("protocol version"), std::string::npos);
  EXPECT_TRUE(s.w.wire.frames.empty());
  EXPECT_FALSE(s.shake.start_sent());
}

TEST(Handshake, RefusesAFileMadeForAnotherStep) {
  Shaking s(1.0);  // the file: 1 mm per code; the controller: 1.25 mm
  s.shake.begin(at_ms(0));
  const HandshakeStep step = s.shake.on_hello(hello_of(1250), at_ms(5));
  ASSERT_EQ(step.kind, Kind::kEnded);
  EXPECT_EQ(step.ending.code, ExitCode::kUsageOrBadFile);
  EXPECT_NE(step.ending.message.find("step geometry mismatch"), std::string::npos);
  EXPECT_TRUE(s.w.wire.frames.empty());
}

TEST(Handshake, AcceptsAStepWithinTheToleranceAndABareFileWithAWarning) {
  Shaking within(1.2504);
  within.shake.begin(at_ms(0));
  EXPECT_EQ(within.shake.on_hello(hello_of(1250), at_ms(5)).kind, Kind::kConnected);
  EXPECT_FALSE(within.w.notices.saw("geometry"));
  Shaking bare(std::nullopt);
  bare.shake.begin(at_ms(0));
  EXPECT_EQ(bare.shake.on_hello(hello_of(1000), at_ms(5)).kind, Kind::kConnected);
  EXPECT_TRUE(bare.w.notices.saw("geometry"));
  EXPECT_EQ(bare.phase, Phase::kQuerying);
}

TEST(Handshake, StartsAnIdleControllerAndTakesTheAckThatShowsTheJobRunning) {
  Shaking s;
  s.connect();
  EXPECT_EQ(s.shake.on_status(status_of(ControllerState::kIdle), at_ms(10)).kind, Kind::kWaiting);
  EXPECT_EQ(s.phase, Phase::kStarting);
  EXPECT_TRUE(s.shake.start_sent());
  const auto starts = s.w.wire.of(MessageType::kStart);
  ASSERT_EQ(starts.size(), 1u);
  StartMsg start{};
  ASSERT_EQ(decode_message(static_cast<uint8_t>(MessageType::kStart), starts[0].body.data(),
                           starts[0].body.size(), &start),
            DecodeResult::kOk);
  EXPECT_EQ(start.first_index, 100u);
  EXPECT_EQ(start.end_index, 300u);
  const AckMsg ack = s.ack_waiting(ControllerState::kRunning, 100, 100, 512);
  ASSERT_TRUE(s.commands.take_ack(ack));
  const HandshakeStep step = s.shake.on_start_acked(ack, at_ms(20));
  ASSERT_EQ(step.kind, Kind::kStarted);
  EXPECT_EQ(step.next_index, 100u);
  EXPECT_EQ(step.credit, 512u);
  EXPECT_FALSE(step.held);
}

TEST(Handshake, AStartAckWithOtherIndicesAsksForAReissue) {
  Shaking s;
  s.connect();
  s.shake.on_status(status_of(ControllerState::kIdle), at_ms(10));
  const AckMsg ack = s.ack_waiting(ControllerState::kRunning, 0, 0, 512);  // an older job's START
  ASSERT_TRUE(s.commands.take_ack(ack));
  EXPECT_EQ(s.shake.on_start_acked(ack, at_ms(20)).kind, Kind::kReissue);
}

TEST(Handshake, AbortsAStaleJobBeforeStart) {
  Shaking s;
  s.connect();
  s.shake.on_status(status_of(ControllerState::kHold, 40, 60, 999), at_ms(10));
  EXPECT_TRUE(s.w.notices.saw("stale_job"));
  EXPECT_EQ(s.phase, Phase::kClearing);
  EXPECT_EQ(s.w.wire.count(MessageType::kAbort), 1u);
  EXPECT_EQ(s.w.wire.count(MessageType::kStart), 0u) << "no START while the old job is there";
  const AckMsg ack = s.ack_waiting(ControllerState::kIdle, 60, 40);
  ASSERT_TRUE(s.commands.take_ack(ack));
  s.shake.on_stale_job_aborted(ack, at_ms(20));
  EXPECT_EQ(s.w.wire.count(MessageType::kStart), 1u);
  EXPECT_EQ(s.phase, Phase::kStarting);
}

TEST(Handshake, LeavesAStaleJobAloneWhenToldAndStops) {
  SessionOptions o;
  o.abort_stale_job = false;
  Shaking s(1.25, o);
  s.connect();
  const HandshakeStep step = s.shake.on_status(status_of(ControllerState::kRunning, 40, 60, 999), at_ms(10));
  ASSERT_EQ(step.kind, Kind::kEnded);
  EXPECT_EQ(step.ending.code, ExitCode::kPortError);
  EXPECT_EQ(s.w.wire.count(MessageType::kAbort), 0u);
}

TEST(Handshake, TakesOverItsOwnStartHeldUntouchedByTheWatchdog) {
  Shaking s;
  s.connect();
  s.shake.on_status(status_of(ControllerState::kIdle), at_ms(10));
  ASSERT_TRUE(s.shake.start_sent());
  // START's ACK was lost; the repeat's ACK says HOLD: ask again, and STATUS shows our job.
  const AckMsg ack = s.ack_waiting(ControllerState::kHold, 100, 100);
  ASSERT_TRUE(s.commands.take_ack(ack));
  EXPECT_EQ(s.shake.on_start_acked(ack, at_ms(2000)).kind, Kind::kWaiting);
  EXPECT_EQ(s.phase, Phase::kQuerying);
  const HandshakeStep step = s.shake.on_status(status_of(ControllerState::kHold, 100, 100, 300), at_ms(2010));
  ASSERT_EQ(step.kind, Kind::kStarted);
  EXPECT_TRUE(step.held);
  EXPECT_EQ(step.credit, 512u);
  EXPECT_TRUE(s.w.notices.saw("start_held"));
}

TEST(Handshake, AHeldJobThatRanSomeCodesIsNotTakenOverButAborted) {
  // Our job's end, but codes from 100 on executed or queued: not untouched, so not ours to run.
  for (const auto& [done, next] : {std::pair<uint32_t, uint32_t>{105, 105}, {100, 110}}) {
    Shaking t;
    t.connect();
    t.shake.on_status(status_of(ControllerState::kIdle), at_ms(10));
    const HandshakeStep step = t.shake.on_status(status_of(ControllerState::kHold, done, next, 300), at_ms(20));
    EXPECT_EQ(step.kind, Kind::kWaiting) << done << " " << next;
    EXPECT_EQ(t.w.wire.count(MessageType::kAbort), 1u) << done << " " << next;
  }
}

TEST(Handshake, AFaultAtConnectEndsTheRunUnlessClearingWasAsked) {
  Shaking s;
  s.connect();
  StatusMsg fault = status_of(ControllerState::kFault);
  fault.fault = FaultCode::kEmergencyStop;
  const HandshakeStep step = s.shake.on_status(fault, at_ms(10));
  ASSERT_EQ(step.kind, Kind::kEnded);
  EXPECT_EQ(step.ending.code, ExitCode::kControllerFault);
  EXPECT_EQ(s.verdict.outcome().fault, FaultCode::kEmergencyStop);
  EXPECT_EQ(s.w.wire.count(MessageType::kClearFault), 0u);

  SessionOptions o;
  o.clear_fault = true;
  Shaking c(1.25, o);
  c.connect();
  EXPECT_EQ(c.shake.on_status(fault, at_ms(10)).kind, Kind::kWaiting);
  EXPECT_EQ(c.w.wire.count(MessageType::kClearFault), 1u);
  const AckMsg ack = c.ack_waiting(ControllerState::kIdle, 0, 0);
  ASSERT_TRUE(c.commands.take_ack(ack));
  c.shake.on_clear_fault_acked(ack, at_ms(20));
  EXPECT_EQ(c.w.wire.count(MessageType::kStart), 1u);
  // Cleared once only: a second fault ends the run.
  c.shake.on_refused(MessageType::kStart, nak_of(c.commands.seq(), NakReason::kBadState, 0), at_ms(30));
  EXPECT_EQ(c.shake.on_status(fault, at_ms(40)).kind, Kind::kEnded);
}

TEST(Handshake, AStartRefusedAsBadStateIsRetriedTwiceThenNotTheHandshakes) {
  Shaking s;
  s.connect();
  for (int i = 0; i < 2; ++i) {
    s.shake.on_status(status_of(ControllerState::kIdle), at_ms(10 + i));
    EXPECT_EQ(s.shake.on_refused(MessageType::kStart, nak_of(0, NakReason::kBadState, 0), at_ms(20 + i)).kind,
              Kind::kWaiting);
    EXPECT_FALSE(s.shake.start_sent());
    EXPECT_EQ(s.phase, Phase::kQuerying);
  }
  s.shake.on_status(status_of(ControllerState::kIdle), at_ms(30));
  EXPECT_EQ(s.shake.on_refused(MessageType::kStart, nak_of(0, NakReason::kBadState, 0), at_ms(40)).kind,
            Kind::kNotMine);
  EXPECT_EQ(s.shake.on_refused(MessageType::kClearFault, nak_of(0, NakReason::kBadState, 0), at_ms(50)).ending.code,
            ExitCode::kControllerFault);
}

}  // namespace
}  // namespace autoseal::sender
