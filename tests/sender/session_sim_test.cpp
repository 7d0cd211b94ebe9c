// StreamSession against the real firmware core (sim::SimMachine) in simulated time: exactly once
// through abort, fault, pause, link loss, geometry, stale jobs, duplicate seqs (the lossy-line,
// chaos and reset sweeps are in session_faults_test.cpp).
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <map>
#include <optional>
#include <random>

#include "session_sim_checks.h"

namespace autoseal::sender {
namespace {

using testing::job_of;
using testing::make_codes;
using testing::RecordingObserver;
using testing::SimHarness;
using std::chrono::milliseconds;

TEST(SessionSim, CompletesACleanJobExactlyOnceWithinCredit) {
  SimHarness sim(1);
  const auto codes = make_codes(600, 1);
  RecordingObserver obs;
  const Job job = job_of(codes, 0, 1.25);
  StreamSession s(job, prepared(sim, job, 7), sim, obs);
  sim.run(s, 120'000);
  ASSERT_TRUE(s.finished());
  EXPECT_EQ(s.outcome().code, ExitCode::kDone) << s.outcome().message;
  EXPECT_TRUE(s.outcome().motors_off_confirmed);
  expect_exactly_once(sim.executed, codes);
  EXPECT_EQ(s.stats().naks[static_cast<size_t>(NakReason::kQueueFull)], 0u);
  EXPECT_EQ(s.stats().codes_retransmitted, 0u);
  EXPECT_LE(s.stats().max_in_flight_codes, 512u);
  EXPECT_EQ(sim.machine().rx_overruns(), 0u);
  ASSERT_TRUE(s.last_status().has_value());
  EXPECT_EQ(s.last_status()->underruns, 0u);
}

TEST(SessionSim, HeartbeatsKeepTheLineBusyAtLeastEvery100msDuringTheJob) {
  SimHarness sim(2);
  const auto codes = make_codes(100, 2);
  RecordingObserver obs;
  const Job job = job_of(codes, 0, 1.25);
  StreamSession s(job, prepared(sim, job, 1), sim, obs);
  sim.run(s, 60'000);
  ASSERT_EQ(s.outcome().code, ExitCode::kDone);
  EXPECT_GT(s.stats().heartbeats, 10u);
  // From the first CODES frame to the end, no gap over the heartbeat interval (write_times holds
  // the job's writes: the lone 0x00, then one per frame sent).
  const auto first_codes = std::find(obs.sent_types.begin(), obs.sent_types.end(),
                                     static_cast<uint8_t>(MessageType::kCodes));
  ASSERT_NE(first_codes, obs.sent_types.end());
  Duration worst{0};
  for (size_t i = 2 + static_cast<size_t>(first_codes - obs.sent_types.begin()); i < sim.write_times.size(); ++i) {
    worst = std::max(worst, std::chrono::duration_cast<Duration>(sim.write_times[i] - sim.write_times[i - 1]));
  }
  EXPECT_LE(worst, milliseconds(101));
}

TEST(SessionSim, AbortSendsAbortAndConfirmsMotorsOff) {
  SimHarness sim(6);
  const auto codes = make_codes(400, 6);
  RecordingObserver obs;
  const Job job = job_of(codes, 0, 1.25);
  StreamSession s(job, prepared(sim, job, 1), sim, obs);
  sim.run(s, 120'000, [&](uint64_t ms) {
    if (ms == 3000) s.request_abort(sim.now());
  });
  ASSERT_EQ(s.outcome().code, ExitCode::kAborted) << s.outcome().message;
  EXPECT_TRUE(s.outcome().motors_off_confirmed);
  EXPECT_EQ(sim.machine().controller().state(), ControllerState::kIdle);
  EXPECT_TRUE(std::find(obs.sent_types.begin(), obs.sent_types.end(),
                        static_cast<uint8_t>(MessageType::kAbort)) != obs.sent_types.end());
  const size_t executed = sim.executed.size();
  EXPECT_EQ(s.outcome().done_index, executed) << "the ABORT's ACK tells where the motors stopped";
  EXPECT_GT(executed, 10u);
  EXPECT_LT(executed, codes.size());
  sim.idle(2000);
  EXPECT_EQ(sim.executed.size(), executed) << "a code ran after the abort was confirmed";
}

TEST(SessionSim, AbortWithADeadLineEndsBoundedAsLinkLost) {
  SimHarness sim(7);
  const auto codes = make_codes(400, 7);
  RecordingObserver obs;
  const Job job = job_of(codes, 0, 1.25);
  StreamSession s(job, prepared(sim, job, 1), sim, obs);
  const uint64_t t0 = sim.machine().elapsed_ms();  // after the preparation
  uint64_t aborted_at = 0;
  sim.run(s, 120'000, [&](uint64_t ms) {
    if (ms == 3000) {
      sim.to_host.cut = true;
      sim.to_controller.cut = true;
      s.request_abort(sim.now());
      aborted_at = ms;
    }
  });
  ASSERT_TRUE(s.finished());
  EXPECT_EQ(s.outcome().code, ExitCode::kLinkLost) << s.outcome().message;
  EXPECT_FALSE(s.outcome().motors_off_confirmed);
  EXPECT_NE(s.outcome().message.find("NOT confirmed"), std::string::npos);
  EXPECT_LE(sim.machine().elapsed_ms() - t0, aborted_at + 2100 + 10);
  // The controller's own watchdog stops the motors.
  sim.idle(1500);
  EXPECT_NE(sim.machine().controller().state(), ControllerState::kRunning);
}

TEST(SessionSim, ASilentControllerMidJobIsLinkLostWithinBoundedTime) {
  SimHarness sim(8);
  const auto codes = make_codes(400, 8);
  RecordingObserver obs;
  const Job job = job_of(codes, 0, 1.25);
  StreamSession s(job, prepared(sim, job, 1), sim, obs);
  const uint64_t t0 = sim.machine().elapsed_ms();  // after the preparation
  sim.run(s, 120'000, [&](uint64_t ms) {
    if (ms == 4000) sim.to_host.cut = true;
  });
  ASSERT_EQ(s.outcome().code, ExitCode::kLinkLost) << s.outcome().message;
  EXPECT_TRUE(s.outcome().job_started);
  // 2 s of silence, then at most 1 s trying to ABORT.
  EXPECT_GE(sim.machine().elapsed_ms() - t0, 4000u + 2000u);
  EXPECT_LE(sim.machine().elapsed_ms() - t0, 4000u + 3000u + 20u);
}

TEST(SessionSim, NobodyAnsweringIsAPortErrorAfterTheConnectTimeout) {
  SimHarness sim(9);
  sim.to_host.cut = true;
  const auto codes = make_codes(10, 9);
  RecordingObserver obs;
  StreamSession s(Job{codes, 0, 1.25}, options_with_seq(1), sim, obs);
  sim.run(s, 60'000);
  ASSERT_EQ(s.outcome().code, ExitCode::kPortError);
  EXPECT_EQ(sim.machine().elapsed_ms(), 3550u)
      << "3 s, 500 ms of quiet line after the last CONNECT (2.75 s), then 300 ms for an answer";
  EXPECT_FALSE(s.outcome().job_started);
  // It asked with CONNECT after the first second.
  EXPECT_GE(std::count(obs.sent_types.begin(), obs.sent_types.end(),
                       static_cast<uint8_t>(MessageType::kConnect)),
            2);
}

TEST(SessionSim, AMissedBootHelloIsRecoveredWithConnect) {
  SimHarness sim(10);
  sim.to_host.cut = true;  // the power-on HELLO is lost
  sim.idle(50);
  sim.to_host.cut = false;
  const auto codes = make_codes(50, 10);
  const Job job = job_of(codes, 0, 1.25);
  // The machine session before the job (HOME, MOVE_TO) waits for the HELLO, then asks for it.
  RecordingObserver prep_obs;
  const testing::Prepared p = testing::prepare_job(sim, job, 1, &prep_obs);
  ASSERT_EQ(p.outcome.code, ExitCode::kDone) << p.outcome.message;
  ASSERT_FALSE(prep_obs.sent_types.empty());
  EXPECT_EQ(prep_obs.sent_types.front(), static_cast<uint8_t>(MessageType::kConnect));
  // So does the job's session when no HELLO comes (as on a port it opens first: CONNECT after 1 s).
  SessionOptions options = p.options;
  options.timing.connect_probe_after = SessionTiming{}.connect_probe_after;
  RecordingObserver obs;
  StreamSession s(job, options, sim, obs);
  sim.run(s, 60'000);
  ASSERT_EQ(s.outcome().code, ExitCode::kDone) << s.outcome().message;
  EXPECT_EQ(obs.sent_types.front(), static_cast<uint8_t>(MessageType::kConnect));
}

TEST(SessionSim, StepGeometryMismatchIsRefusedBeforeStart) {
  SimHarness sim(11);
  const auto codes = make_codes(50, 11);
  RecordingObserver obs;
  StreamSession s(Job{codes, 0, 1.0}, options_with_seq(1), sim, obs);
  sim.run(s, 10'000);
  ASSERT_EQ(s.outcome().code, ExitCode::kUsageOrBadFile);
  EXPECT_NE(s.outcome().message.find("1 mm per code"), std::string::npos) << s.outcome().message;
  EXPECT_NE(s.outcome().message.find("1.25 mm per code"), std::string::npos);
  EXPECT_TRUE(std::find(obs.sent_types.begin(), obs.sent_types.end(),
                        static_cast<uint8_t>(MessageType::kStart)) == obs.sent_types.end());
  EXPECT_EQ(sim.machine().controller().state(), ControllerState::kIdle);
  EXPECT_TRUE(sim.executed.empty());
}

TEST(SessionSim, BareFileWithoutStepIsAcceptedWithAWarning) {
  SimHarness sim(12);
  const auto codes = make_codes(30, 12);
  RecordingObserver obs;
  const Job job = job_of(codes, 0, std::nullopt);
  StreamSession s(job, prepared(sim, job, 1), sim, obs);
  sim.run(s, 30'000);
  ASSERT_EQ(s.outcome().code, ExitCode::kDone);
  EXPECT_TRUE(obs.saw_notice("geometry"));
}

TEST(SessionSim, EmergencyStopIsAFaultNamedInTheOutcome) {
  SimHarness sim(13);
  const auto codes = make_codes(400, 13);
  RecordingObserver obs;
  const Job job = job_of(codes, 0, 1.25);
  StreamSession s(job, prepared(sim, job, 1), sim, obs);
  const uint64_t t0 = sim.machine().elapsed_ms();  // after the preparation
  sim.run(s, 120'000, [&](uint64_t ms) {
    if (ms == 3000) sim.machine().set_estop(true);
  });
  ASSERT_EQ(s.outcome().code, ExitCode::kControllerFault) << s.outcome().message;
  ASSERT_TRUE(s.outcome().fault.has_value());
  EXPECT_EQ(*s.outcome().fault, FaultCode::kEmergencyStop);
  EXPECT_NE(s.outcome().message.find(fault_code_name(FaultCode::kEmergencyStop)), std::string::npos);
  EXPECT_LE(sim.machine().elapsed_ms() - t0, 3200u);
}

TEST(SessionSim, PauseHoldsTheControllerAndResumeFinishesTheJob) {
  SimHarness sim(14);
  const auto codes = make_codes(300, 14);
  RecordingObserver obs;
  const Job job = job_of(codes, 0, 1.25);
  StreamSession s(job, prepared(sim, job, 1), sim, obs);
  size_t executed_at_hold = 0;
  sim.run(s, 200'000, [&](uint64_t ms) {
    if (ms == 2000) s.request_pause(sim.now());
    if (ms == 3000) {
      EXPECT_EQ(sim.machine().controller().state(), ControllerState::kHold);
      executed_at_hold = sim.executed.size();
    }
    if (ms == 6000) {
      EXPECT_EQ(sim.executed.size(), executed_at_hold) << "moved while paused";
      s.request_resume(sim.now());
    }
  });
  ASSERT_EQ(s.outcome().code, ExitCode::kDone) << s.outcome().message;
  EXPECT_TRUE(obs.saw_notice("pause"));
  EXPECT_TRUE(obs.saw_notice("resume"));
  expect_exactly_once(sim.executed, codes);
}

TEST(SessionSim, AControllerHoldAfterItsWatchdogIsResumed) {
  SimHarness sim(15);
  const auto codes = make_codes(300, 15);
  RecordingObserver obs;
  const Job job = job_of(codes, 0, 1.25);
  StreamSession s(job, prepared(sim, job, 1), sim, obs);
  sim.run(s, 200'000, [&](uint64_t ms) {
    if (ms == 3000) sim.to_controller.cut = true;  // the controller hears nothing for 0.9 s
    if (ms == 3900) sim.to_controller.cut = false;
  });
  ASSERT_EQ(s.outcome().code, ExitCode::kDone) << s.outcome().message;
  EXPECT_TRUE(obs.saw_notice("hold"));
  expect_exactly_once(sim.executed, codes);
}

// A slow, lossy line has backed the RTO off to a second; the PAUSE the user asks for is lost for
// 1.2 s. It is still tried at least eight times within its 2 s (every 250 ms), so the job pauses
// instead of ending as "link lost".
TEST(SessionSim, APauseGetsEightTriesWhenTheRtoHasBackedOff) {
  SimHarness sim(32);
  const auto codes = make_codes(300, 32);
  RecordingObserver obs;
  const Job job = job_of(codes, 0, 1.25);
  SessionOptions options = prepared(sim, job, 1);
  options.timing.min_rto = options.timing.max_rto = milliseconds(1000);
  StreamSession s(job, options, sim, obs);
  sim.run(s, 200'000, [&](uint64_t ms) {
    if (ms == 3000) {
      sim.to_controller.cut = true;
      s.request_pause(sim.now());
    }
    if (ms == 4200) sim.to_controller.cut = false;
    if (ms == 8000) s.request_resume(sim.now());
  });
  ASSERT_EQ(s.outcome().code, ExitCode::kDone) << s.outcome().message;
  EXPECT_TRUE(obs.saw_notice("pause"));
  EXPECT_GE(s.stats().command_retransmits, 4u);
  expect_exactly_once(sim.executed, codes);
}

// START reaches the controller but the line fails both ways before its answer comes back; the
// controller's watchdog holds the new job. The repeated START is answered with HOLD: sealsend
// finds (STATUS) that the held job is its own, untouched, and resumes it instead of aborting and
// starting again.
TEST(SessionSim, AStartWhoseAnswerWasLostAndTheJobHeldIsResumed) {
  SimHarness sim(33);
  const auto codes = make_codes(200, 33);
  RecordingObserver obs;
  const Job job = job_of(codes, 0, 1.25);
  StreamSession s(job, prepared(sim, job, 1), sim, obs);
  std::optional<uint64_t> started_at;
  sim.run(s, 200'000, [&](uint64_t ms) {
    if (!started_at && sim.machine().controller().state() == ControllerState::kRunning) {
      started_at = ms;
      sim.to_host.cut = sim.to_controller.cut = true;
    }
    if (started_at && ms == *started_at + 800) sim.to_host.cut = sim.to_controller.cut = false;
  });
  ASSERT_TRUE(started_at.has_value());
  ASSERT_EQ(s.outcome().code, ExitCode::kDone) << s.outcome().message;
  EXPECT_TRUE(obs.saw_notice("start_held"));
  EXPECT_FALSE(obs.saw_notice("stale_job"));
  expect_exactly_once(sim.executed, codes);
}

TEST(SessionSim, AJobLeftByAnEarlierRunIsAbortedBeforeTheNewStart) {
  SimHarness sim(16);
  const auto codes = make_codes(300, 16);
  RecordingObserver obs;
  {
    const Job job = job_of(codes, 0, 1.25);
    StreamSession crashed(job, prepared(sim, job, 1), sim, obs);
    sim.run(crashed, 2000);  // then the sender vanishes without a word
    ASSERT_FALSE(crashed.finished());
  }
  sim.idle(1000);  // the controller's watchdog holds the job
  ASSERT_EQ(sim.machine().controller().state(), ControllerState::kHold);
  const size_t before = sim.executed.size();
  // The new run (as sealsend does) aborts the held job before it travels to the start of code
  // `before`: the held carriage stopped somewhere along code `before`'s move, not at its start.
  const Job job = job_of(codes, static_cast<uint32_t>(before), 1.25);
  RecordingObserver prep_obs;
  const testing::Prepared p = testing::prepare_job(sim, job, 100, &prep_obs);
  ASSERT_EQ(p.outcome.code, ExitCode::kDone) << p.outcome.message;
  EXPECT_TRUE(std::find(prep_obs.sent_types.begin(), prep_obs.sent_types.end(),
                        static_cast<uint8_t>(MessageType::kAbort)) != prep_obs.sent_types.end());
  ASSERT_EQ(sim.machine().controller().state(), ControllerState::kIdle);
  ASSERT_EQ(sim.executed.size(), before) << "a held code ran during the abort";
  StreamSession resumed(job, p.options, sim, obs);
  sim.run(resumed, 200'000);
  ASSERT_EQ(resumed.outcome().code, ExitCode::kDone) << resumed.outcome().message;
  expect_exactly_once(sim.executed, codes);
}

TEST(SessionSim, AStartThatRepeatsTheLastCommandsSeqIsSentAgainWithANewOne) {
  SimHarness sim(17);
  const auto codes = make_codes(40, 17);
  RecordingObserver obs;
  const Job job = job_of(codes, 0, 1.25);
  const SessionOptions options = prepared(sim, job, 40);
  StreamSession first(job, options, sim, obs);
  sim.run(first, 60'000);
  ASSERT_EQ(first.outcome().code, ExitCode::kDone);
  // After the preparation the first job's session sent CONNECT n, GET_STATUS n + 1, START n + 2
  // (n its first seq), and the controller's last executed command was (START, n + 2). The
  // second job starts where the first ended, with the same seqs: its START repeats that seq.
  const auto more = make_codes(40, 18);
  RecordingObserver obs2;
  sim.executed.clear();
  StreamSession second(job_of(more, 0, 1.25, position_before(codes, 0, static_cast<uint32_t>(codes.size()), testing::kJobStart)),
                       options, sim, obs2);
  sim.run(second, 60'000);
  ASSERT_EQ(second.outcome().code, ExitCode::kDone) << second.outcome().message;
  EXPECT_TRUE(obs2.saw_notice("reissue"));
  expect_exactly_once(sim.executed, more);
}

TEST(SessionSim, ResumeFromStartsTheControllerAtThatIndex) {
  SimHarness sim(19);
  const auto codes = make_codes(200, 19);
  RecordingObserver obs;
  const Job job = job_of(codes, 120, 1.25);
  StreamSession s(job, prepared(sim, job, 1), sim, obs);
  sim.run(s, 60'000);
  ASSERT_EQ(s.outcome().code, ExitCode::kDone) << s.outcome().message;
  expect_exactly_once(sim.executed, codes, 120);
}

}  // namespace
}  // namespace autoseal::sender
