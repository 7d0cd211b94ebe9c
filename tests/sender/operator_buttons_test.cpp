// The job session when the board's operator buttons act on their own (scripted answers, made-up
// time): a feed hold is followed, never resumed behind the operator's back; cycle start on the
// board continues the job (and lifts our own pause); the abort button ends the run with the abort
// exit code and the resume hint. Also START's start point, and START refused for the machine's
// reasons (not homed, not at the start) as named errors.
#include <gtest/gtest.h>

#include <vector>

#include "autoseal/sender/session.h"
#include "machine_fixture.h"

namespace autoseal::sender {
namespace {

using testing::ack_of;
using testing::at_ms;
using testing::machine_status;
using testing::NoticeLog;
using testing::WireLog;
using testing::wire_of;
using std::chrono::milliseconds;

bool contains(const std::string& text, const std::string& what) {
  return text.find(what) != std::string::npos;
}

int64_t ms_of(TimePoint t) { return std::chrono::duration_cast<milliseconds>(t - TimePoint{}).count(); }

constexpr uint32_t kCodes = 100;

// The controller as the test scripts it: every host frame answered with the state it is told.
struct JobBench {
  JobBench() : codes(kCodes, direction_code_from_value(4)), session(job_of(codes), SessionOptions{}, wire, notices) {}

  static Job job_of(const std::vector<DirectionCode>& codes) {
    Job job;
    job.codes = codes;
    job.step_mm = 1.25;
    job.start_x_steps = 10;
    job.start_y_steps = 20;
    return job;
  }

  template <typename Message>
  void answer(const Message& m, int64_t ms) {
    const auto bytes = wire_of(m);
    ASSERT_FALSE(bytes.empty());
    session.on_bytes(bytes, at_ms(ms));
  }

  StatusMsg status(ControllerState s, HoldReason reason = HoldReason::kNone,
                   JobEnd end = JobEnd::kNone) const {
    StatusMsg m = machine_status(s, true);
    m.done_index = done;
    m.next_index = next;
    m.end_index = kCodes;
    m.hold_reason = reason;
    m.job_end = end;
    return m;
  }

  // Answers the frames written since `from`: GET_STATUS with a STATUS, the rest with ACKs.
  void answer_new(size_t from, int64_t ms) {
    for (size_t i = from; i < wire.frames.size(); ++i) {
      const testing::WrittenFrame f = wire.frames[i];
      if (f.type == MessageType::kCodes) {
        CodesMsg m{};
        decode_message(static_cast<uint8_t>(MessageType::kCodes), f.body.data(), f.body.size(), &m);
        next = std::max(next, m.first_index + m.count);
      }
      if (f.type == MessageType::kGetStatus) {
        answer(status(state, hold, job_end), ms);
      } else if (f.type != MessageType::kConnect) {
        answer(ack_of(f.seq, state, next, done, static_cast<uint16_t>(512 - (next - done))), ms);
      }
      if (session.finished()) return;
    }
  }
  void run_until(int64_t to_ms) {
    while (!session.finished()) {
      const TimePoint t = session.next_deadline();
      if (t > at_ms(to_ms)) return;
      const size_t n = wire.frames.size();
      session.service(t);
      answer_new(n, ms_of(t));
    }
  }
  // Connect and start: HELLO, STATUS(IDLE), START's ACK.
  void start() {
    session.begin(at_ms(0));
    answer(testing::machine_hello(), 10);
    answer(status(ControllerState::kIdle), 20);
    const size_t n = wire.frames.size() - 1;  // START
    state = ControllerState::kRunning;
    answer_new(n, 25);
  }

  std::vector<DirectionCode> codes;
  WireLog wire;
  NoticeLog notices;
  StreamSession session;
  ControllerState state = ControllerState::kIdle;
  HoldReason hold = HoldReason::kNone;
  JobEnd job_end = JobEnd::kNone;
  uint32_t next = 0;
  uint32_t done = 0;
};

TEST(OperatorButtons, StartCarriesTheJobsStartPoint) {
  JobBench b;
  b.start();
  const auto starts = b.wire.of(MessageType::kStart);
  ASSERT_EQ(starts.size(), 1u);
  StartMsg start{};
  ASSERT_EQ(decode_message(static_cast<uint8_t>(MessageType::kStart), starts[0].body.data(),
                           starts[0].body.size(), &start),
            DecodeResult::kOk);
  EXPECT_EQ(start.start_x_steps, 10);
  EXPECT_EQ(start.start_y_steps, 20);
  EXPECT_EQ(b.session.phase(), Phase::kStreaming);
}

// The STATUS before START says IDLE with hold_reason "link lost" (a travel move its link
// watchdog stopped earlier). That is not the job's hold: when the board's feed hold then comes
// and the first the host hears of it is an ACK saying HOLD, it asks for STATUS, never RESUMEs.
TEST(OperatorButtons, ALinkLostLeftInIdleByATravelMoveIsNotTakenForTheJobsHold) {
  JobBench b;
  b.session.begin(at_ms(0));
  b.answer(testing::machine_hello(), 10);
  b.answer(b.status(ControllerState::kIdle, HoldReason::kLinkLost), 20);
  const testing::WrittenFrame start = b.wire.frames.back();
  ASSERT_EQ(start.type, MessageType::kStart);
  const size_t n = b.wire.frames.size();
  b.answer(ack_of(start.seq, ControllerState::kRunning, 0, 0, 512), 25);
  ASSERT_EQ(b.session.phase(), Phase::kStreaming);
  // The feed hold at once: the first ACKs of the job say HOLD, its STATUS was lost.
  b.state = ControllerState::kHold;
  b.hold = HoldReason::kOperator;
  b.answer_new(n, 26);
  b.run_until(3000);
  EXPECT_FALSE(b.session.finished());
  EXPECT_EQ(b.wire.count(MessageType::kResume), 0u) << "the operator resumes a feed hold";
  EXPECT_TRUE(b.notices.saw("operator_hold"));
}

TEST(OperatorButtons, AFeedHoldOnTheBoardIsFollowedAndNeverResumedFromHere) {
  JobBench b;
  b.start();
  b.done = 30;
  b.run_until(300);
  b.state = ControllerState::kHold;
  b.hold = HoldReason::kOperator;
  b.run_until(3000);
  EXPECT_FALSE(b.session.finished());
  EXPECT_EQ(b.wire.count(MessageType::kResume), 0u) << "the operator resumes a feed hold";
  EXPECT_TRUE(b.notices.saw("operator_hold"));
  EXPECT_GE(b.wire.count(MessageType::kHeartbeat), 20u) << "the link stays alive while held";
  // Cycle start on the board: the controller runs again and the job completes.
  b.state = ControllerState::kRunning;
  b.hold = HoldReason::kNone;
  b.done = kCodes;
  b.state = ControllerState::kIdle;
  b.job_end = JobEnd::kCompleted;
  b.run_until(5000);
  ASSERT_TRUE(b.session.finished());
  EXPECT_EQ(b.session.outcome().code, ExitCode::kDone);
}

TEST(OperatorButtons, RRequestsTheResumeOfABoardsFeedHold) {
  JobBench b;
  b.start();
  b.state = ControllerState::kHold;
  b.hold = HoldReason::kOperator;
  b.run_until(1000);
  ASSERT_TRUE(b.notices.saw("operator_hold"));
  b.session.request_resume(at_ms(1001));
  EXPECT_EQ(b.wire.count(MessageType::kResume), 1u);
}

TEST(OperatorButtons, AWatchdogHoldIsStillResumedOnceTheStatusSaysSo) {
  JobBench b;
  b.start();
  b.state = ControllerState::kHold;
  b.hold = HoldReason::kLinkLost;
  b.run_until(1000);
  EXPECT_GE(b.wire.count(MessageType::kResume), 1u);
  EXPECT_TRUE(b.notices.saw("hold"));
}

TEST(OperatorButtons, CycleStartOnTheBoardLiftsOurOwnPause) {
  JobBench b;
  b.start();
  b.session.request_pause(at_ms(30));
  b.state = ControllerState::kHold;
  b.hold = HoldReason::kHostPause;
  b.answer_new(b.wire.frames.size() - 1, 31);
  b.run_until(500);
  ASSERT_TRUE(b.session.progress().paused);
  b.state = ControllerState::kRunning;
  b.hold = HoldReason::kNone;
  b.run_until(800);
  EXPECT_FALSE(b.session.progress().paused);
  EXPECT_EQ(b.wire.count(MessageType::kPause), 1u) << "not paused again behind the operator";
}

TEST(OperatorButtons, TheBoardsAbortEndsTheRunWithTheAbortCodeAndTheResumeHint) {
  JobBench b;
  b.start();
  b.done = 50;
  b.run_until(300);
  b.state = ControllerState::kIdle;
  b.job_end = JobEnd::kOperatorAbort;
  b.run_until(2000);
  ASSERT_TRUE(b.session.finished());
  const Outcome& o = b.session.outcome();
  EXPECT_EQ(o.code, ExitCode::kAborted);
  EXPECT_TRUE(o.operator_abort);
  EXPECT_TRUE(o.motors_off_confirmed);
  EXPECT_EQ(o.done_index, 50u);
  EXPECT_TRUE(contains(o.message, "abort button")) << o.message;
  EXPECT_TRUE(contains(o.message, "--resume-from 50")) << o.message;
}

TEST(OperatorButtons, StartRefusedForTheMachinesReasonsIsANamedErrorWithExit4) {
  for (const NakReason reason : {NakReason::kNotHomed, NakReason::kNotAtStart, NakReason::kOutsideTravel}) {
    JobBench b;
    b.session.begin(at_ms(0));
    b.answer(testing::machine_hello(), 10);
    b.answer(b.status(ControllerState::kIdle), 20);
    const auto starts = b.wire.of(MessageType::kStart);
    ASSERT_EQ(starts.size(), 1u);
    b.answer(testing::nak_of(starts[0].seq, reason, 0), 25);
    ASSERT_TRUE(b.session.finished()) << nak_reason_name(reason);
    const Outcome& o = b.session.outcome();
    EXPECT_EQ(o.code, ExitCode::kControllerFault);
    EXPECT_EQ(o.refusal, reason);
    EXPECT_TRUE(contains(o.message, "refused START")) << o.message;
    EXPECT_TRUE(contains(o.message, "Nothing was executed")) << o.message;
  }
}

TEST(OperatorButtons, ASoftLimitFaultMidJobNamesItAndTheIndex) {
  JobBench b;
  b.start();
  b.done = 40;
  b.run_until(300);
  b.state = ControllerState::kFault;
  StatusMsg fault = b.status(ControllerState::kFault);
  fault.fault = FaultCode::kSoftLimit;
  b.answer(fault, 301);
  ASSERT_TRUE(b.session.finished());
  EXPECT_EQ(b.session.outcome().code, ExitCode::kControllerFault);
  EXPECT_EQ(b.session.outcome().fault, FaultCode::kSoftLimit);
  EXPECT_TRUE(contains(b.session.outcome().message, "below 40")) << b.session.outcome().message;
}

}  // namespace
}  // namespace autoseal::sender
