// The machine session alone, with scripted HELLO, ACK, NAK, STATUS and SETTING answers and
// made-up time: homing through HOMING to IDLE and homed, travel moves with STATUS polls often
// enough for the controller's link timeout, continuous jogs refreshed inside the dead-man, the
// settings (SETTING matched by request_seq, a save that waits for the EEPROM write), Ctrl-C
// during a move, and each refusal and fault as a named error with its exit code.
#include "autoseal/sender/machine_session.h"

#include <gtest/gtest.h>

#include <set>

#include "machine_fixture.h"

namespace autoseal::sender {
namespace {

using testing::ack_of;
using testing::at_ms;
using testing::fault_status;
using testing::MachineBench;
using testing::machine_status;
using testing::nak_of;
using std::chrono::milliseconds;

bool contains(const std::string& text, const std::string& what) {
  return text.find(what) != std::string::npos;
}

// Commands of `type` sent, each seq once (a retry keeps its seq).
size_t commands_sent(const MachineBench& b, MessageType type) {
  std::set<uint8_t> seqs;
  for (const auto& f : b.wire.of(type)) seqs.insert(f.seq);
  return seqs.size();
}

int64_t ms_of(TimePoint t) {
  return std::chrono::duration_cast<milliseconds>(t - TimePoint{}).count();
}

TEST(MachineSession, ConnectsWithHelloAndStatusThenIsIdle) {
  MachineBench b;
  b.session.begin(at_ms(0));
  EXPECT_EQ(b.wire.flushes, 0) << "nothing before the first probe: a Mega's bootloader listens";
  EXPECT_TRUE(b.wire.frames.empty());
  EXPECT_FALSE(b.session.idle());
  b.answer(testing::machine_hello(), 10);
  ASSERT_EQ(b.wire.count(MessageType::kGetStatus), 1u);
  b.answer(machine_status(ControllerState::kIdle, false), 20);
  EXPECT_TRUE(b.session.idle());
  ASSERT_TRUE(b.session.geometry());
  EXPECT_EQ(b.session.geometry()->travel_x_mm, 500);
}

TEST(MachineSession, NoHelloIsAPortErrorAfterConnectProbes) {
  MachineBench b;
  b.session.begin(at_ms(0));
  // 3 s of CONNECT probes, 500 ms of quiet line after the last (2.75 s), the question, 300 ms.
  int64_t ms = 0;
  for (; ms <= 4000 && !b.session.finished(); ms += 10) b.session.service(at_ms(ms));
  ASSERT_TRUE(b.session.finished());
  EXPECT_EQ(ms - 10, 3550);
  EXPECT_EQ(b.wire.raw.size(), 1u) << "the bootloader question, once, before giving up";
  EXPECT_EQ(b.session.outcome().code, ExitCode::kPortError);
  EXPECT_GE(b.wire.count(MessageType::kConnect), 4u);
  EXPECT_TRUE(contains(b.session.outcome().message, "no controller answered"));
}

TEST(MachineSession, OnAPortAlreadyTalkedThroughConnectGoesAtOnce) {
  MachineOptions o;
  o.timing.connect_probe_after = milliseconds(0);
  MachineBench b(o);
  b.session.begin(at_ms(0));
  b.session.service(b.session.next_deadline());
  EXPECT_EQ(b.wire.count(MessageType::kConnect), 1u);
  EXPECT_EQ(ms_of(b.session.next_deadline()), 250) << "the next probe";
}

TEST(MachineSession, HomeWaitsThroughHomingUntilIdleAndHomed) {
  MachineBench b;
  b.connect(machine_status(ControllerState::kIdle, false));
  b.session.enqueue(MachineOp::home(), at_ms(30));
  ASSERT_EQ(b.wire.count(MessageType::kHome), 1u);
  HomeMsg home{};
  const auto& f = b.last(MessageType::kHome);
  ASSERT_EQ(decode_message(static_cast<uint8_t>(MessageType::kHome), f.body.data(), f.body.size(), &home),
            DecodeResult::kOk);
  EXPECT_EQ(home.axes, kHomeX | kHomeY);
  b.answer(b.ack(MessageType::kHome, ControllerState::kHoming), 35);
  EXPECT_FALSE(b.session.idle());
  b.run_answering(3000, machine_status(ControllerState::kHoming, false));
  EXPECT_FALSE(b.session.idle()) << "still homing";
  EXPECT_FALSE(b.session.finished());
  b.run_answering(3200, machine_status(ControllerState::kIdle, true));
  EXPECT_TRUE(b.session.idle());
  EXPECT_TRUE(b.notices.saw("homed"));
  EXPECT_EQ(b.session.outcome().code, ExitCode::kDone);
}

TEST(MachineSession, WhileHomingAHostFrameGoesAtLeastEvery100ms) {
  MachineBench b;
  b.connect(machine_status(ControllerState::kIdle, false));
  b.session.enqueue(MachineOp::home(), at_ms(30));
  b.answer(b.ack(MessageType::kHome, ControllerState::kHoming), 31);
  const size_t before = b.wire.frames.size();
  std::vector<int64_t> sent;
  while (true) {
    const TimePoint t = b.session.next_deadline();
    if (t > at_ms(5000)) break;
    const size_t n = b.wire.frames.size();
    b.session.service(t);
    for (size_t i = n; i < b.wire.frames.size(); ++i) {
      sent.push_back(ms_of(t));
      if (b.wire.frames[i].type == MessageType::kGetStatus) b.answer(machine_status(ControllerState::kHoming, false), ms_of(t));
    }
  }
  ASSERT_GT(b.wire.frames.size(), before + 40);
  for (size_t i = 1; i < sent.size(); ++i) EXPECT_LE(sent[i] - sent[i - 1], 100) << "at " << sent[i];
}

// A lossy line: two STATUS answers in three lost. The GET_STATUS waiting for its answer goes
// again within 100 ms of the last frame (its retry at the RTO would be 250 ms later: at --speed 2
// in sealsim that is the image's whole 500 ms watchdog), with its seq.
TEST(MachineSession, WhileHomingWithStatusAnswersLostAHostFrameStillGoesEvery100ms) {
  MachineBench b;
  b.connect(machine_status(ControllerState::kIdle, false));
  b.session.enqueue(MachineOp::home(), at_ms(30));
  b.answer(b.ack(MessageType::kHome, ControllerState::kHoming), 31);
  std::vector<int64_t> sent;
  size_t polls = 0;
  size_t repeats = 0;
  uint8_t last_seq = 0;
  while (true) {
    const TimePoint t = b.session.next_deadline();
    if (t > at_ms(5000)) break;
    const size_t n = b.wire.frames.size();
    b.session.service(t);
    for (size_t i = n; i < b.wire.frames.size(); ++i) {
      const auto f = b.wire.frames[i];
      sent.push_back(ms_of(t));
      ASSERT_EQ(f.type, MessageType::kGetStatus);
      if (polls > 0 && f.seq == last_seq) ++repeats;
      last_seq = f.seq;
      if (++polls % 3 == 0) b.answer(machine_status(ControllerState::kHoming, false), ms_of(t));
    }
  }
  ASSERT_FALSE(b.session.finished()) << b.session.outcome().message;
  ASSERT_GT(sent.size(), 45u);
  EXPECT_GT(repeats, sent.size() / 2) << "a lost answer's GET_STATUS goes again with its seq";
  EXPECT_LE(sent.front() - 31, 100);
  for (size_t i = 1; i < sent.size(); ++i) EXPECT_LE(sent[i] - sent[i - 1], 100) << "at " << sent[i];
}

// HOME accepted (the controller homes) but its ACK lost: HOME goes again with its seq (a repeat
// the controller only ACKs again) at least every 100 ms until the ACK arrives.
TEST(MachineSession, AHomeWhoseAckIsLostIsSentAgainWithin100ms) {
  MachineBench b;
  b.connect(machine_status(ControllerState::kIdle, false));
  b.session.enqueue(MachineOp::home(), at_ms(30));
  const uint8_t seq = b.last(MessageType::kHome).seq;
  std::vector<int64_t> sent{30};
  while (b.session.next_deadline() <= at_ms(1000)) {
    const TimePoint t = b.session.next_deadline();
    const size_t n = b.wire.frames.size();
    b.session.service(t);
    for (size_t i = n; i < b.wire.frames.size(); ++i) {
      EXPECT_EQ(b.wire.frames[i].type, MessageType::kHome);
      EXPECT_EQ(b.wire.frames[i].seq, seq);
      sent.push_back(ms_of(t));
    }
  }
  ASSERT_GE(sent.size(), 10u);
  for (size_t i = 1; i < sent.size(); ++i) EXPECT_LE(sent[i] - sent[i - 1], 100) << "at " << sent[i];
  b.answer(b.ack(MessageType::kHome, ControllerState::kHoming), 1001);
  b.run_answering(1500, machine_status(ControllerState::kIdle, true));
  EXPECT_TRUE(b.session.idle());
  EXPECT_TRUE(b.notices.saw("homed"));
}

// Nothing moves while a settings command waits, and a SAVE_SETTINGS again starts the EEPROM
// write over: its retries stay at the RTO (250 ms here), not the 100 ms keepalive.
TEST(MachineSession, AnUnansweredSaveIsRetriedAtTheRtoNotEvery100ms) {
  MachineBench b;
  b.connect(machine_status(ControllerState::kIdle, true));
  b.session.enqueue(MachineOp::save_settings(), at_ms(30));
  while (b.session.next_deadline() <= at_ms(1000)) b.session.service(b.session.next_deadline());
  EXPECT_GE(b.wire.count(MessageType::kSaveSettings), 3u);
  EXPECT_LE(b.wire.count(MessageType::kSaveSettings), 4u);
}

TEST(MachineSession, HomingFailedIsAFaultNamingTheAxisWithExit4) {
  MachineBench b;
  b.connect(machine_status(ControllerState::kIdle, false));
  b.session.enqueue(MachineOp::home(), at_ms(30));
  b.answer(b.ack(MessageType::kHome, ControllerState::kHoming), 35);
  b.run_answering(2000, fault_status(FaultCode::kHomingFailed,
                                     static_cast<uint8_t>(HomingFailure::kXNotFound)));
  ASSERT_TRUE(b.session.finished());
  const MachineOutcome& o = b.session.outcome();
  EXPECT_EQ(o.code, ExitCode::kControllerFault);
  EXPECT_EQ(o.fault, FaultCode::kHomingFailed);
  EXPECT_TRUE(o.motors_off_confirmed);
  EXPECT_TRUE(contains(o.message, homing_failure_name(HomingFailure::kXNotFound))) << o.message;
  EXPECT_TRUE(contains(o.message, "HOME")) << o.message;
  EXPECT_EQ(commands_sent(b, MessageType::kHome), 1u) << "a fault is never retried";
}

TEST(MachineSession, HomingThatEndsIdleButNotHomedIsAnError) {
  MachineBench b;
  b.connect(machine_status(ControllerState::kIdle, false));
  b.session.enqueue(MachineOp::home(), at_ms(30));
  b.answer(b.ack(MessageType::kHome, ControllerState::kHoming), 35);
  b.run_answering(2000, machine_status(ControllerState::kIdle, false));
  ASSERT_TRUE(b.session.finished());
  EXPECT_EQ(b.session.outcome().code, ExitCode::kControllerFault);
  EXPECT_TRUE(contains(b.session.outcome().message, "not homed"));
  EXPECT_EQ(commands_sent(b, MessageType::kHome), 1u) << "the abort button's stop is never retried";
}

TEST(MachineSession, MoveToLandsWhenIdleAtTheTarget) {
  MachineBench b;
  b.connect(machine_status(ControllerState::kIdle, true));
  b.session.enqueue(MachineOp::move_to(4800, 9600, 0), at_ms(30));
  MoveToMsg move{};
  const auto& f = b.last(MessageType::kMoveTo);
  ASSERT_EQ(decode_message(static_cast<uint8_t>(MessageType::kMoveTo), f.body.data(), f.body.size(), &move),
            DecodeResult::kOk);
  EXPECT_EQ(move.x_counts, 4800);
  EXPECT_EQ(move.y_counts, 9600);
  b.answer(b.ack(MessageType::kMoveTo, ControllerState::kMoving), 35);
  b.run_answering(1000, machine_status(ControllerState::kMoving, true, 2000, 4000));
  EXPECT_FALSE(b.session.idle());
  b.run_answering(1200, machine_status(ControllerState::kIdle, true, 4801, 9598));
  EXPECT_TRUE(b.session.idle());
}

TEST(MachineSession, AMoveThatStopsShortOfItsTargetIsAnError) {
  MachineBench b;
  b.connect(machine_status(ControllerState::kIdle, true));
  b.session.enqueue(MachineOp::move_to(48000, 0, 0), at_ms(30));
  b.answer(b.ack(MessageType::kMoveTo, ControllerState::kMoving), 35);
  b.run_answering(1000, machine_status(ControllerState::kIdle, true, 20000, 0));
  ASSERT_TRUE(b.session.finished());
  EXPECT_EQ(b.session.outcome().code, ExitCode::kControllerFault);
  EXPECT_TRUE(contains(b.session.outcome().message, "stopped short")) << b.session.outcome().message;
  EXPECT_TRUE(contains(b.session.outcome().message, "abort button")) << b.session.outcome().message;
  EXPECT_EQ(commands_sent(b, MessageType::kMoveTo), 1u) << "a stop that was not the link's: no retry";
}

StatusMsg link_stopped(bool homed, int32_t x = 0, int32_t y = 0) {
  StatusMsg s = machine_status(ControllerState::kIdle, homed, x, y);
  s.hold_reason = HoldReason::kLinkLost;
  return s;
}

// The controller's link watchdog braked the homing (IDLE, not homed, hold_reason link lost): the
// line lost the host's frames, so HOME goes again with a fresh seq, and the homing completes.
TEST(MachineSession, AHomingTheLinkWatchdogStoppedIsHomedAgain) {
  MachineBench b;
  b.connect(machine_status(ControllerState::kIdle, false));
  b.session.enqueue(MachineOp::home(), at_ms(30));
  const uint8_t first = b.last(MessageType::kHome).seq;
  b.answer(b.ack(MessageType::kHome, ControllerState::kHoming), 35);
  b.run_answering(500, machine_status(ControllerState::kHoming, false));
  b.run_answering(600, link_stopped(false));
  ASSERT_FALSE(b.session.finished()) << b.session.outcome().message;
  ASSERT_EQ(commands_sent(b, MessageType::kHome), 2u);
  EXPECT_NE(b.last(MessageType::kHome).seq, first) << "a new command, not a repeat";
  EXPECT_TRUE(b.notices.saw("link_stop"));
  b.answer(b.ack(MessageType::kHome, ControllerState::kHoming), 610);
  b.run_answering(1000, machine_status(ControllerState::kHoming, false));
  b.run_answering(1200, machine_status(ControllerState::kIdle, true));
  EXPECT_TRUE(b.session.idle());
  EXPECT_TRUE(b.notices.saw("homed"));
  EXPECT_EQ(commands_sent(b, MessageType::kHome), 2u);
}

TEST(MachineSession, ATravelMoveTheLinkWatchdogStoppedShortGoesOnToItsTarget) {
  MachineBench b;
  b.connect(machine_status(ControllerState::kIdle, true));
  b.session.enqueue(MachineOp::move_to(48000, 0, 0), at_ms(30));
  b.answer(b.ack(MessageType::kMoveTo, ControllerState::kMoving), 35);
  b.run_answering(300, link_stopped(true, 20000, 0));
  ASSERT_FALSE(b.session.finished()) << b.session.outcome().message;
  ASSERT_EQ(commands_sent(b, MessageType::kMoveTo), 2u);
  EXPECT_EQ(b.last(MessageType::kMoveTo).body, b.wire.of(MessageType::kMoveTo)[0].body)
      << "the same target";
  b.answer(b.ack(MessageType::kMoveTo, ControllerState::kMoving), 310);
  b.run_answering(800, machine_status(ControllerState::kIdle, true, 48000, 0));
  EXPECT_TRUE(b.session.idle());
  EXPECT_EQ(b.session.outcome().code, ExitCode::kDone);
}

// A line that keeps losing frames: after kMaxLinkStopRetries retries the session ends as a lost
// link (exit 5), not a controller fault.
TEST(MachineSession, AMoveTheLinkWatchdogKeepsStoppingEndsAsALostLink) {
  MachineBench b;
  b.connect(machine_status(ControllerState::kIdle, false));
  b.session.enqueue(MachineOp::home(), at_ms(30));
  int64_t t = 30;
  for (int i = 0; i <= MachineSession::kMaxLinkStopRetries && !b.session.finished(); ++i) {
    b.answer(b.ack(MessageType::kHome, ControllerState::kHoming), t + 5);
    b.run_answering(t + 300, link_stopped(false));
    t += 400;
  }
  ASSERT_TRUE(b.session.finished());
  EXPECT_EQ(b.session.outcome().code, ExitCode::kLinkLost);
  EXPECT_TRUE(contains(b.session.outcome().message, "link watchdog")) << b.session.outcome().message;
  EXPECT_EQ(commands_sent(b, MessageType::kHome), 1u + MachineSession::kMaxLinkStopRetries);
}

struct RefusalCase {
  NakReason reason;
  const char* words;
};

TEST(MachineSession, EachRefusalOfAMoveIsNamedWithExit4) {
  for (const RefusalCase c : {RefusalCase{NakReason::kNotHomed, "not homed"},
                              RefusalCase{NakReason::kOutsideTravel, "outside the travel (0..500 x 0..400 mm)"},
                              RefusalCase{NakReason::kBadState, "not allowed while it is IDLE"},
                              RefusalCase{NakReason::kBadField, "BAD_FIELD"}}) {
    MachineBench b;
    b.connect(machine_status(ControllerState::kIdle, false));
    b.session.enqueue(MachineOp::move_to(100, 100, 0), at_ms(30));
    b.answer(b.nak(MessageType::kMoveTo, c.reason), 35);
    ASSERT_TRUE(b.session.finished());
    EXPECT_EQ(b.session.outcome().code, ExitCode::kControllerFault) << nak_reason_name(c.reason);
    EXPECT_EQ(b.session.outcome().refusal, c.reason);
    EXPECT_TRUE(contains(b.session.outcome().message, c.words)) << b.session.outcome().message;
    EXPECT_TRUE(contains(b.session.outcome().message, "MOVE_TO")) << b.session.outcome().message;
  }
}

TEST(MachineSession, NotHomedSaysHowToHome) {
  MachineBench b;
  b.connect(machine_status(ControllerState::kIdle, false));
  b.session.enqueue(MachineOp::move_to(100, 100, 0), at_ms(30));
  b.answer(b.nak(MessageType::kMoveTo, NakReason::kNotHomed), 35);
  EXPECT_TRUE(contains(b.session.outcome().message, "sealsend home"));
}

TEST(MachineSession, AFirmwareWithoutTheCommandIsAPortErrorNotARefusal) {
  MachineBench b;
  b.connect(machine_status(ControllerState::kIdle, false));
  b.session.enqueue(MachineOp::home(), at_ms(30));
  b.answer(b.nak(MessageType::kHome, NakReason::kUnknownType), 35);
  EXPECT_EQ(b.session.outcome().code, ExitCode::kPortError);
  EXPECT_TRUE(contains(b.session.outcome().message, "does not know HOME"));
}

TEST(MachineSession, AnUnansweredCommandIsRetriedWithItsSeqThenTheLinkIsLost) {
  MachineBench b;
  b.connect(machine_status(ControllerState::kIdle, true));
  b.session.enqueue(MachineOp::move_to(100, 100, 0), at_ms(30));
  const uint8_t seq = b.last(MessageType::kMoveTo).seq;
  while (!b.session.finished()) {
    const TimePoint t = b.session.next_deadline();
    ASSERT_LE(t, at_ms(30 + 2000));
    b.session.service(t);
  }
  EXPECT_EQ(b.session.outcome().code, ExitCode::kLinkLost);
  const auto moves = b.wire.of(MessageType::kMoveTo);
  EXPECT_GE(moves.size(), static_cast<size_t>(CommandChannel::kMinTries));
  for (const auto& m : moves) EXPECT_EQ(m.seq, seq);
}

TEST(MachineSession, AContinuousJogIsRefreshedInsideTheDeadManUntilStopped) {
  MachineBench b;
  b.connect(machine_status(ControllerState::kIdle, true));
  b.session.enqueue(MachineOp::jog(1000, 0, 5000, true), at_ms(30));
  b.answer(b.ack(MessageType::kJog, ControllerState::kJogging), 32);
  EXPECT_TRUE(b.session.jogging());
  EXPECT_TRUE(b.session.idle()) << "the caller may queue the stop";
  b.run_answering(2000, machine_status(ControllerState::kJogging, true));
  const auto jogs = b.wire.of(MessageType::kJog);
  ASSERT_GE(jogs.size(), 20u);
  for (const auto& j : jogs) EXPECT_EQ(j.body, jogs.front().body) << "a refresh is the same jog";
  b.session.enqueue(MachineOp::jog_stop(), at_ms(2001));
  JogMsg stop{};
  const auto& f = b.last(MessageType::kJog);
  ASSERT_EQ(decode_message(static_cast<uint8_t>(MessageType::kJog), f.body.data(), f.body.size(), &stop),
            DecodeResult::kOk);
  EXPECT_EQ(stop.dx_counts, 0);
  EXPECT_EQ(stop.dy_counts, 0);
  EXPECT_FALSE(b.session.jogging());
  b.answer(b.ack(MessageType::kJog, ControllerState::kJogging), 2003);
  const size_t jogs_after_stop = b.wire.count(MessageType::kJog);
  b.run_answering(2500, machine_status(ControllerState::kIdle, true));
  EXPECT_TRUE(b.session.idle());
  EXPECT_EQ(b.wire.count(MessageType::kJog), jogs_after_stop) << "no refresh after the stop";
}

TEST(MachineSession, ContinuousJogRefreshesAreAtMost100msApart) {
  MachineBench b;
  b.connect(machine_status(ControllerState::kIdle, true));
  b.session.enqueue(MachineOp::jog(0, -1000, 0, true), at_ms(30));
  b.answer(b.ack(MessageType::kJog, ControllerState::kJogging), 30);
  std::vector<int64_t> jog_times{30};
  while (true) {
    const TimePoint t = b.session.next_deadline();
    if (t > at_ms(3000)) break;
    const size_t n = b.wire.frames.size();
    b.session.service(t);
    for (size_t i = n; i < b.wire.frames.size(); ++i) {
      const auto f = b.wire.frames[i];
      if (f.type == MessageType::kJog) {
        jog_times.push_back(ms_of(t));
        b.answer(ack_of(f.seq, ControllerState::kJogging, 0, 0, 0), ms_of(t));
      } else if (f.type == MessageType::kGetStatus) {
        b.answer(machine_status(ControllerState::kJogging, true), ms_of(t));
      }
    }
  }
  ASSERT_GE(jog_times.size(), 30u);
  for (size_t i = 1; i < jog_times.size(); ++i) EXPECT_LE(jog_times[i] - jog_times[i - 1], 100);
}

TEST(MachineSession, AJogThatReachesTheSoftLimitStopsRefreshing) {
  MachineBench b;
  b.connect(machine_status(ControllerState::kIdle, true));
  b.session.enqueue(MachineOp::jog(1000, 0, 0, true), at_ms(30));
  b.answer(b.ack(MessageType::kJog, ControllerState::kJogging), 31);
  b.run_answering(500, machine_status(ControllerState::kIdle, true, 240000, 0));
  EXPECT_FALSE(b.session.jogging());
  EXPECT_TRUE(b.notices.saw("jog_stopped"));
  const size_t jogs = b.wire.count(MessageType::kJog);
  b.run_answering(1500, machine_status(ControllerState::kIdle, true, 240000, 0));
  EXPECT_EQ(b.wire.count(MessageType::kJog), jogs);
}

TEST(MachineSession, CloseStopsARunningContinuousJogFirst) {
  MachineBench b;
  b.connect(machine_status(ControllerState::kIdle, true));
  b.session.enqueue(MachineOp::jog(1000, 0, 0, true), at_ms(30));
  b.answer(b.ack(MessageType::kJog, ControllerState::kJogging), 31);
  b.session.close(at_ms(40));
  EXPECT_FALSE(b.session.finished());
  b.answer(b.ack(MessageType::kJog, ControllerState::kJogging), 42);
  b.run_answering(500, machine_status(ControllerState::kIdle, true));
  EXPECT_TRUE(b.session.finished());
  EXPECT_EQ(b.session.outcome().code, ExitCode::kDone);
}

TEST(MachineSession, InteractiveRefusalsAreWarningsAndTheSessionGoesOn) {
  MachineOptions o;
  o.refusals_end_session = false;
  MachineBench b(o);
  b.connect(machine_status(ControllerState::kIdle, true));
  b.session.enqueue(MachineOp::jog(-480, 0, 0, false), at_ms(30));
  b.answer(b.nak(MessageType::kJog, NakReason::kOutsideTravel), 32);
  EXPECT_FALSE(b.session.finished());
  EXPECT_TRUE(b.session.idle());
  EXPECT_TRUE(b.notices.saw("refused"));
}

TEST(MachineSession, GetSettingTakesOnlyTheSettingThatNamesItsSeq) {
  MachineBench b;
  b.connect(machine_status(ControllerState::kIdle, false));
  const uint8_t id = find_setting("travel_x_mm")->id;
  b.session.enqueue(MachineOp::get_setting(id), at_ms(30));
  const uint8_t seq = b.last(MessageType::kGetSetting).seq;
  const auto count = static_cast<uint8_t>(settings_table().size());
  b.answer(SettingMsg{static_cast<uint8_t>(seq + 1), id, count, 999}, 32);
  EXPECT_FALSE(b.session.setting(id)) << "an answer to another request";
  EXPECT_FALSE(b.session.idle());
  b.answer(SettingMsg{seq, id, count, 480}, 33);
  EXPECT_EQ(b.session.setting(id), 480);
  EXPECT_TRUE(b.session.idle());
}

TEST(MachineSession, ASettingOutOfTheControllersRangeIsRefusedWithItsNameAndRange) {
  MachineBench b;
  b.connect(machine_status(ControllerState::kIdle, false));
  const uint8_t id = find_setting("travel_x_mm")->id;
  b.session.enqueue(MachineOp::set_setting(id, 5000), at_ms(30));
  b.answer(b.nak(MessageType::kSetSetting, NakReason::kBadField), 32);
  ASSERT_TRUE(b.session.finished());
  EXPECT_EQ(b.session.outcome().code, ExitCode::kControllerFault);
  EXPECT_TRUE(contains(b.session.outcome().message, "travel_x_mm = 5000")) << b.session.outcome().message;
  EXPECT_TRUE(contains(b.session.outcome().message, "10..2000")) << b.session.outcome().message;
}

TEST(MachineSession, SaveWaitsUntilTheEepromWriteIsOver) {
  MachineBench b;
  b.connect(machine_status(ControllerState::kIdle, false));
  b.session.enqueue(MachineOp::set_setting(find_setting("travel_x_mm")->id, 480), at_ms(30));
  b.answer(b.ack(MessageType::kSetSetting, ControllerState::kIdle), 31);
  EXPECT_TRUE(b.session.idle());
  b.session.enqueue(MachineOp::save_settings(), at_ms(32));
  b.answer(b.ack(MessageType::kSaveSettings, ControllerState::kIdle), 33);
  StatusMsg saving = machine_status(ControllerState::kIdle, false);
  saving.flags = kFlagSettingsSaving | kFlagSettingsUnsaved;
  b.run_answering(1000, saving);
  EXPECT_FALSE(b.session.idle()) << "still writing";
  StatusMsg saved = machine_status(ControllerState::kIdle, false);
  saved.settings_origin = SettingsOrigin::kStored;
  b.run_answering(1200, saved);
  EXPECT_TRUE(b.session.idle());
  EXPECT_TRUE(b.notices.saw("saved"));
}

TEST(MachineSession, CtrlCDuringAMoveAbortsAndConfirmsTheMotorsOff) {
  MachineBench b;
  b.connect(machine_status(ControllerState::kIdle, true));
  b.session.enqueue(MachineOp::move_to(48000, 0, 0), at_ms(30));
  b.answer(b.ack(MessageType::kMoveTo, ControllerState::kMoving), 31);
  b.run_answering(500, machine_status(ControllerState::kMoving, true, 1000, 0));
  b.session.request_abort(at_ms(501));
  ASSERT_EQ(b.wire.count(MessageType::kAbort), 1u);
  EXPECT_FALSE(b.session.finished());
  b.answer(b.ack(MessageType::kAbort, ControllerState::kIdle), 505);
  ASSERT_TRUE(b.session.finished());
  EXPECT_EQ(b.session.outcome().code, ExitCode::kAborted);
  EXPECT_TRUE(b.session.outcome().motors_off_confirmed);
}

TEST(MachineSession, AnAbortNeverAnsweredIsALostLinkWithAWarning) {
  MachineBench b;
  b.connect(machine_status(ControllerState::kIdle, true));
  b.session.enqueue(MachineOp::jog(1000, 0, 0, true), at_ms(30));
  b.answer(b.ack(MessageType::kJog, ControllerState::kJogging), 31);
  b.session.request_abort(at_ms(40));
  while (!b.session.finished()) b.session.service(b.session.next_deadline());
  EXPECT_EQ(b.session.outcome().code, ExitCode::kLinkLost);
  EXPECT_TRUE(contains(b.session.outcome().message, "NOT confirmed"));
  EXPECT_EQ(b.wire.of(MessageType::kJog).size(), 1u) << "no refresh once aborting";
}

TEST(MachineSession, CtrlCWhileNothingMovesEndsWithoutAbort) {
  MachineBench b;
  b.connect(machine_status(ControllerState::kIdle, true));
  b.session.request_abort(at_ms(30));
  EXPECT_TRUE(b.session.finished());
  EXPECT_EQ(b.session.outcome().code, ExitCode::kAborted);
  EXPECT_EQ(b.wire.count(MessageType::kAbort), 0u);
}

TEST(MachineSession, ALimitFaultDuringAJogNamesTheSwitch) {
  MachineBench b;
  b.connect(machine_status(ControllerState::kIdle, true));
  b.session.enqueue(MachineOp::jog(4800, 0, 0, false), at_ms(30));
  b.answer(b.ack(MessageType::kJog, ControllerState::kJogging), 31);
  b.run_answering(500, fault_status(FaultCode::kLimit, static_cast<uint8_t>(LimitSwitchId::kXMax)));
  ASSERT_TRUE(b.session.finished());
  EXPECT_EQ(b.session.outcome().code, ExitCode::kControllerFault);
  EXPECT_EQ(b.session.outcome().fault, FaultCode::kLimit);
  EXPECT_TRUE(contains(b.session.outcome().message, "X-max")) << b.session.outcome().message;
  EXPECT_TRUE(contains(b.session.outcome().message, "sealsend home")) << b.session.outcome().message;
}

TEST(MachineSession, AResetAfterConnectingEndsTheSessionSayingHomingIsLost) {
  MachineBench b;
  b.connect(machine_status(ControllerState::kIdle, true));
  HelloMsg again = testing::machine_hello();
  again.session_id = testing::kSession + 1;
  again.reset_cause = ResetCause::kExternal;
  b.answer(again, 40);
  ASSERT_TRUE(b.session.finished());
  EXPECT_EQ(b.session.outcome().code, ExitCode::kControllerReset);
  EXPECT_TRUE(contains(b.session.outcome().message, "no longer homed"));
}

TEST(MachineSession, ClearFaultAtConnectWhenAsked) {
  MachineOptions o;
  o.clear_fault = true;
  MachineBench b(o);
  b.connect(fault_status(FaultCode::kLimit, static_cast<uint8_t>(LimitSwitchId::kYMin)));
  ASSERT_EQ(b.wire.count(MessageType::kClearFault), 1u);
  b.answer(b.ack(MessageType::kClearFault, ControllerState::kIdle), 30);
  b.answer(machine_status(ControllerState::kIdle, false), 35);
  EXPECT_TRUE(b.session.idle());
}

TEST(MachineSession, AStaleJobIsAbortedUntilTheMotorsAreOffWithAFreshSeqWhenTakenForARepeat) {
  MachineBench b;
  b.connect(machine_status(ControllerState::kHold, true));
  b.session.enqueue(MachineOp::abort_job(), at_ms(30));
  const uint8_t first = b.last(MessageType::kAbort).seq;
  b.answer(b.ack(MessageType::kAbort, ControllerState::kHold), 31);  // a repeat to the controller
  ASSERT_EQ(b.wire.count(MessageType::kAbort), 2u);
  EXPECT_NE(b.last(MessageType::kAbort).seq, first);
  EXPECT_FALSE(b.session.idle());
  b.answer(b.ack(MessageType::kAbort, ControllerState::kIdle), 33);
  EXPECT_TRUE(b.session.idle());
  EXPECT_FALSE(b.session.finished());
}

}  // namespace
}  // namespace autoseal::sender
