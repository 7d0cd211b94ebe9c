// StreamSession against the real firmware core (sim::SimMachine) in simulated time: exactly once
// under loss, reset, abort, fault, pause, link loss, geometry, stale jobs, duplicate seqs.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <map>
#include <optional>
#include <random>

#include "autoseal/testing/recording_observer.h"
#include "autoseal/testing/simulated_line.h"

namespace autoseal::sender {
namespace {

using testing::make_codes;
using testing::RecordingObserver;
using testing::SimHarness;
using std::chrono::milliseconds;

// Every index of [first, end) exactly once, in order, each with the file's code.
void expect_exactly_once(const std::vector<core::CodeDone>& executed,
                         const std::vector<DirectionCode>& codes,
                         uint32_t first = 0) {
  ASSERT_EQ(executed.size(), codes.size() - first);
  for (size_t i = 0; i < executed.size(); ++i) {
    ASSERT_EQ(executed[i].index, first + i) << "at row " << i;
    ASSERT_EQ(executed[i].code, codes[first + i]) << "at index " << first + i;
  }
}

SessionOptions options_with_seq(uint8_t seq) {
  SessionOptions o;
  o.first_seq = seq;
  return o;
}

TEST(SessionSim, CompletesACleanJobExactlyOnceWithinCredit) {
  SimHarness sim(1);
  const auto codes = make_codes(600, 1);
  RecordingObserver obs;
  StreamSession s(Job{codes, 0, 1.25}, options_with_seq(7), sim, obs);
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
  StreamSession s(Job{codes, 0, 1.25}, options_with_seq(1), sim, obs);
  sim.run(s, 60'000);
  ASSERT_EQ(s.outcome().code, ExitCode::kDone);
  EXPECT_GT(s.stats().heartbeats, 10u);
  // From the first CODES frame to the end, no gap over the heartbeat interval.
  Duration worst{0};
  for (size_t i = 3; i < sim.write_times.size(); ++i) {
    worst = std::max(worst, std::chrono::duration_cast<Duration>(sim.write_times[i] - sim.write_times[i - 1]));
  }
  EXPECT_LE(worst, milliseconds(101));
}

// Logs, with the simulated time, a test's events, sealsend's notices, the commands it sends and
// the controller's states, for a failure's message.
class ChaosLog : public RecordingObserver {
 public:
  explicit ChaosLog(SimHarness& sim) : sim_(sim) {}
  void add(const std::string& line) { text += std::to_string(sim_.machine().elapsed_ms()) + " ms: " + line + "\n"; }
  void on_notice(Severity severity, const char* kind, const std::string& line) override {
    RecordingObserver::on_notice(severity, kind, line);
    add(std::string(kind) + ": " + line);
  }
  void on_frame_sent(uint8_t type, uint8_t seq, std::span<const uint8_t> wire) override {
    RecordingObserver::on_frame_sent(type, seq, wire);
    const auto t = static_cast<MessageType>(type);
    if (t != MessageType::kCodes && t != MessageType::kHeartbeat) {
      add(std::string("sent ") + message_type_name(type) + " seq " + std::to_string(seq));
    }
  }
  void on_frame_received(uint8_t type, uint8_t seq, std::span<const uint8_t>) override {
    if (static_cast<MessageType>(type) != MessageType::kAck) add(std::string("got ") + message_type_name(type) + " seq " + std::to_string(seq));
  }
  void on_invalid_frame(const char* problem, std::span<const uint8_t> wire) override {
    add(std::string("invalid frame (") + problem + ", " + std::to_string(wire.size()) + " bytes)");
  }
  void on_status(const StatusMsg& status) override {
    add(std::string("STATUS ") + controller_state_name(status.state) + " hold " +
        std::to_string(static_cast<int>(status.hold_reason)) + " done " + std::to_string(status.done_index));
  }
  std::string text;

 private:
  SimHarness& sim_;
};

class SessionSimLossy : public ::testing::TestWithParam<uint64_t> {};

TEST_P(SessionSimLossy, ExactlyOnceInOrderWithFaultsBothWays) {
  const uint64_t seed = GetParam();
  SimHarness sim(seed);
  sim.make_lossy();
  const auto codes = make_codes(1500, seed);
  ChaosLog obs(sim);
  StreamSession s(Job{codes, 0, 1.25}, options_with_seq(static_cast<uint8_t>(seed * 37)), sim, obs);
  sim.run(s, 400'000);
  ASSERT_TRUE(s.finished());
  ASSERT_EQ(s.outcome().code, ExitCode::kDone) << s.outcome().message << "\n" << obs.text;
  expect_exactly_once(sim.executed, codes);
  EXPECT_GT(s.stats().rewinds + s.stats().timeouts, 0u) << "the faults must have bitten";
  EXPECT_GT(s.stats().invalid_frames, 0u);
}

// Four seeds by default; AUTOSEAL_SEEDS=N sweeps seeds 1..N (a search for rare races, by hand).
uint64_t lossy_seed_count() {
  const char* text = std::getenv("AUTOSEAL_SEEDS");
  const uint64_t n = text != nullptr ? std::strtoull(text, nullptr, 10) : 0;
  return n > 0 ? n : 4;
}
INSTANTIATE_TEST_SUITE_P(Seeds, SessionSimLossy, ::testing::Range<uint64_t>(1, lossy_seed_count() + 1));

// Chaos: the lossy test's line, cut one way or both for up to 1.2 s at random moments (long
// enough for the controller's watchdog), and the user pausing and resuming at random. The job
// must end done with every index once, in order. (A sweep, AUTOSEAL_SEEDS=600, also shows the two
// designed give-ups about once in 150 runs: every HELLO lost for the 3 s connect timeout, and a
// PAUSE unanswered for 2 s around a cut, which ends the job with ABORT. The log says which.)
class SessionSimChaos : public ::testing::TestWithParam<uint64_t> {};

TEST_P(SessionSimChaos, EveryIndexOnceInOrderWhateverTheLineAndTheUserDo) {
  const uint64_t seed = GetParam();
  SimHarness sim(seed + 1000);
  sim.make_lossy();
  const auto codes = make_codes(600, seed + 1000);
  ChaosLog obs(sim);
  StreamSession s(Job{codes, 0, 1.25}, options_with_seq(static_cast<uint8_t>(seed * 11)), sim, obs);
  std::mt19937_64 random(seed);
  const auto chance = [&](double p) { return std::uniform_real_distribution<double>(0, 1)(random) < p; };
  uint64_t cut_until = 0;
  uint64_t clear_until = 0;  // 2 s of line after each cut: two cuts in a row are one long one
  bool paused = false;
  sim.run(s, 1'000'000, [&](uint64_t ms) {
    if (cut_until != 0 && ms >= cut_until) {
      sim.to_controller.cut = sim.to_host.cut = false;
      cut_until = 0;
      clear_until = ms + 2000;
    } else if (cut_until == 0 && ms >= clear_until && chance(1.0 / 4000)) {
      const int which = static_cast<int>(random() % 3);
      sim.to_controller.cut = which != 1;
      sim.to_host.cut = which != 0;
      cut_until = ms + 100 + random() % 1100;
      obs.add(std::string("cut ") + (which == 0 ? "to controller" : which == 1 ? "to host" : "both ways") +
              " until " + std::to_string(cut_until));
    }
    const bool toggle = chance(1.0 / 5000);
    if (toggle || (paused && chance(1.0 / 3000))) {
      paused = toggle && !paused;
      paused ? s.request_pause(sim.now()) : s.request_resume(sim.now());
      obs.add(paused ? "user: pause" : "user: resume");
    }
  });
  ASSERT_TRUE(s.finished()) << "still running after 1000 s of simulated time\n" << obs.text;
  ASSERT_EQ(s.outcome().code, ExitCode::kDone) << s.outcome().message << "\n" << obs.text;
  expect_exactly_once(sim.executed, codes);
}

// Eight seeds by default; AUTOSEAL_SEEDS=N sweeps 1..N.
INSTANTIATE_TEST_SUITE_P(Seeds, SessionSimChaos,
                         ::testing::Range<uint64_t>(1, std::max<uint64_t>(8, lossy_seed_count()) + 1));

TEST(SessionSim, ControllerResetStopsWithTheKnownIndexAndResumeCompletesOnce) {
  SimHarness sim(5);
  const auto codes = make_codes(400, 5);
  constexpr uint32_t kResetAfter = 150;  // reset right after code 149 completes
  bool reset_due = false;
  sim.on_code_done = [&](const core::CodeDone& d) {
    if (d.index + 1 == kResetAfter) reset_due = true;
  };
  RecordingObserver obs;
  StreamSession first(Job{codes, 0, 1.25}, options_with_seq(3), sim, obs);
  sim.run(first, 120'000, [&](uint64_t) {
    if (reset_due) {
      reset_due = false;
      sim.machine().reset(ResetCause::kSimulated);
    }
  });
  ASSERT_TRUE(first.finished());
  ASSERT_EQ(first.outcome().code, ExitCode::kControllerReset) << first.outcome().message;
  // Code-0 (no move) codes finish in the tick they start, so a few may follow code 149.
  const auto truth = static_cast<uint32_t>(sim.executed.size());
  ASSERT_GE(truth, kResetAfter);
  const uint32_t reported = first.outcome().done_index;
  // The rebooted controller's HELLO names the old session's progress: the index is exact.
  EXPECT_TRUE(first.outcome().done_index_exact);
  EXPECT_EQ(reported, truth);
  EXPECT_NE(first.outcome().message.find("--resume-from " + std::to_string(reported)), std::string::npos);
  EXPECT_TRUE(first.outcome().new_session_id.has_value());
  // Nothing moves after the reset, however long we wait.
  sim.idle(2000);
  ASSERT_EQ(sim.executed.size(), truth);

  // The user puts the robot back at the start of the next code and resumes where sealsend said.
  StreamSession second(Job{codes, reported, 1.25}, options_with_seq(90), sim, obs);
  sim.run(second, 120'000);
  ASSERT_EQ(second.outcome().code, ExitCode::kDone) << second.outcome().message;
  expect_exactly_once(sim.executed, codes);
}

// Runs a 400-code job and resets the controller once code 149 is done; `hello_lost` drops what
// the controller sends for 30 ms after the reset (its boot HELLO among it).
Outcome run_into_reset(SimHarness& sim, ResetCause cause, bool hello_lost) {
  const auto codes = make_codes(400, 7);
  bool reset_due = false;
  uint64_t cut_until = 0;
  sim.on_code_done = [&](const core::CodeDone& d) {
    if (d.index + 1 == 150) reset_due = true;
  };
  RecordingObserver obs;
  StreamSession s(Job{codes, 0, 1.25}, options_with_seq(11), sim, obs);
  sim.run(s, 120'000, [&](uint64_t ms) {
    if (reset_due) {
      reset_due = false;
      sim.machine().reset(cause);
      if (hello_lost) {
        sim.to_host.cut = true;
        cut_until = ms + 30;
      }
    }
    if (sim.to_host.cut && ms >= cut_until) sim.to_host.cut = false;
  });
  EXPECT_TRUE(s.finished());
  return s.outcome();
}

// A reset at a random point of a job on the lossy line: sealsend must stop with the reset's exit
// code and tell the truth about what ran (exact when the new HELLO arrives, else a range that
// holds the truth), and a resume from the truth completes the job with no index twice.
class SessionSimLossyReset : public ::testing::TestWithParam<uint64_t> {};

TEST_P(SessionSimLossyReset, TheReportHoldsTheTruthAndResumingCompletesOnce) {
  const uint64_t seed = GetParam();
  SimHarness sim(seed + 2000);
  sim.make_lossy();
  const auto codes = make_codes(400, seed + 2000);
  const uint32_t reset_after = 50 + static_cast<uint32_t>(seed * 7919 % 300);
  bool reset_due = false;
  sim.on_code_done = [&](const core::CodeDone& d) {
    if (d.index + 1 == reset_after) reset_due = true;
  };
  ChaosLog obs(sim);
  StreamSession first(Job{codes, 0, 1.25}, options_with_seq(static_cast<uint8_t>(seed * 13)), sim, obs);
  sim.run(first, 400'000, [&](uint64_t) {
    if (reset_due) {
      reset_due = false;
      obs.add("reset");
      sim.machine().reset(ResetCause::kSimulated);
    }
  });
  ASSERT_TRUE(first.finished());
  ASSERT_EQ(first.outcome().code, ExitCode::kControllerReset) << first.outcome().message << "\n" << obs.text;
  const auto truth = static_cast<uint32_t>(sim.executed.size());
  const Outcome& o = first.outcome();
  if (o.done_index_exact) {
    EXPECT_EQ(o.done_index, truth) << o.message;
  } else {
    EXPECT_LE(o.done_index, truth) << o.message;
    EXPECT_GE(o.acked_index, truth) << o.message;
  }
  sim.on_code_done = nullptr;
  ChaosLog obs2(sim);
  StreamSession second(Job{codes, truth, 1.25}, options_with_seq(static_cast<uint8_t>(seed * 13 + 100)), sim, obs2);
  sim.run(second, 400'000);
  ASSERT_EQ(second.outcome().code, ExitCode::kDone) << second.outcome().message << "\n" << obs2.text;
  expect_exactly_once(sim.executed, codes);
}

INSTANTIATE_TEST_SUITE_P(Seeds, SessionSimLossyReset, ::testing::Range<uint64_t>(1, lossy_seed_count() + 1));

TEST(SessionSim, ResetWhoseHelloIsLostIsStillReportedExactly) {
  SimHarness sim(8);
  const Outcome outcome = run_into_reset(sim, ResetCause::kSimulated, true);
  ASSERT_EQ(outcome.code, ExitCode::kControllerReset) << outcome.message;
  EXPECT_TRUE(outcome.done_index_exact) << "CONNECT fetched the HELLO again: " << outcome.message;
  EXPECT_EQ(outcome.done_index, sim.executed.size());
}

TEST(SessionSim, PowerCycleMidJobReportsTheRangeItKnows) {
  SimHarness sim(9);
  const Outcome outcome = run_into_reset(sim, ResetCause::kPowerOn, false);
  ASSERT_EQ(outcome.code, ExitCode::kControllerReset) << outcome.message;
  // RAM did not survive: nothing exact to report, so never more than is known to have run.
  EXPECT_FALSE(outcome.done_index_exact);
  EXPECT_LE(outcome.done_index, sim.executed.size());
  EXPECT_GE(outcome.acked_index, sim.executed.size());
  EXPECT_NE(outcome.message.find("may have run"), std::string::npos) << outcome.message;
}

TEST(SessionSim, AbortSendsAbortAndConfirmsMotorsOff) {
  SimHarness sim(6);
  const auto codes = make_codes(400, 6);
  RecordingObserver obs;
  StreamSession s(Job{codes, 0, 1.25}, options_with_seq(1), sim, obs);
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
  StreamSession s(Job{codes, 0, 1.25}, options_with_seq(1), sim, obs);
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
  EXPECT_LE(sim.machine().elapsed_ms(), aborted_at + 2100 + 10);
  // The controller's own watchdog stops the motors.
  sim.idle(1500);
  EXPECT_NE(sim.machine().controller().state(), ControllerState::kRunning);
}

TEST(SessionSim, ASilentControllerMidJobIsLinkLostWithinBoundedTime) {
  SimHarness sim(8);
  const auto codes = make_codes(400, 8);
  RecordingObserver obs;
  StreamSession s(Job{codes, 0, 1.25}, options_with_seq(1), sim, obs);
  sim.run(s, 120'000, [&](uint64_t ms) {
    if (ms == 4000) sim.to_host.cut = true;
  });
  ASSERT_EQ(s.outcome().code, ExitCode::kLinkLost) << s.outcome().message;
  EXPECT_TRUE(s.outcome().job_started);
  // 2 s of silence, then at most 1 s trying to ABORT.
  EXPECT_GE(sim.machine().elapsed_ms(), 4000u + 2000u);
  EXPECT_LE(sim.machine().elapsed_ms(), 4000u + 3000u + 20u);
}

TEST(SessionSim, NobodyAnsweringIsAPortErrorAfterTheConnectTimeout) {
  SimHarness sim(9);
  sim.to_host.cut = true;
  const auto codes = make_codes(10, 9);
  RecordingObserver obs;
  StreamSession s(Job{codes, 0, 1.25}, options_with_seq(1), sim, obs);
  sim.run(s, 60'000);
  ASSERT_EQ(s.outcome().code, ExitCode::kPortError);
  EXPECT_EQ(sim.machine().elapsed_ms(), 3000u);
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
  RecordingObserver obs;
  StreamSession s(Job{codes, 0, 1.25}, options_with_seq(1), sim, obs);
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
  StreamSession s(Job{codes, 0, std::nullopt}, options_with_seq(1), sim, obs);
  sim.run(s, 30'000);
  ASSERT_EQ(s.outcome().code, ExitCode::kDone);
  EXPECT_TRUE(obs.saw_notice("geometry"));
}

TEST(SessionSim, EmergencyStopIsAFaultNamedInTheOutcome) {
  SimHarness sim(13);
  const auto codes = make_codes(400, 13);
  RecordingObserver obs;
  StreamSession s(Job{codes, 0, 1.25}, options_with_seq(1), sim, obs);
  sim.run(s, 120'000, [&](uint64_t ms) {
    if (ms == 3000) sim.machine().set_estop(true);
  });
  ASSERT_EQ(s.outcome().code, ExitCode::kControllerFault) << s.outcome().message;
  ASSERT_TRUE(s.outcome().fault.has_value());
  EXPECT_EQ(*s.outcome().fault, FaultCode::kEmergencyStop);
  EXPECT_NE(s.outcome().message.find(fault_code_name(FaultCode::kEmergencyStop)), std::string::npos);
  EXPECT_LE(sim.machine().elapsed_ms(), 3200u);
}

TEST(SessionSim, PauseHoldsTheControllerAndResumeFinishesTheJob) {
  SimHarness sim(14);
  const auto codes = make_codes(300, 14);
  RecordingObserver obs;
  StreamSession s(Job{codes, 0, 1.25}, options_with_seq(1), sim, obs);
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
  StreamSession s(Job{codes, 0, 1.25}, options_with_seq(1), sim, obs);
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
  SessionOptions options = options_with_seq(1);
  options.timing.min_rto = options.timing.max_rto = milliseconds(1000);
  StreamSession s(Job{codes, 0, 1.25}, options, sim, obs);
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
  StreamSession s(Job{codes, 0, 1.25}, options_with_seq(1), sim, obs);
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
    StreamSession crashed(Job{codes, 0, 1.25}, options_with_seq(1), sim, obs);
    sim.run(crashed, 2000);  // then the sender vanishes without a word
    ASSERT_FALSE(crashed.finished());
  }
  sim.idle(1000);  // the controller's watchdog holds the job
  ASSERT_EQ(sim.machine().controller().state(), ControllerState::kHold);
  const size_t before = sim.executed.size();
  StreamSession resumed(Job{codes, static_cast<uint32_t>(before), 1.25}, options_with_seq(100), sim, obs);
  sim.run(resumed, 200'000);
  ASSERT_EQ(resumed.outcome().code, ExitCode::kDone) << resumed.outcome().message;
  EXPECT_TRUE(obs.saw_notice("stale_job"));
  expect_exactly_once(sim.executed, codes);
}

TEST(SessionSim, AStartThatRepeatsTheLastCommandsSeqIsSentAgainWithANewOne) {
  SimHarness sim(17);
  const auto codes = make_codes(40, 17);
  RecordingObserver obs;
  StreamSession first(Job{codes, 0, 1.25}, options_with_seq(50), sim, obs);
  sim.run(first, 60'000);
  ASSERT_EQ(first.outcome().code, ExitCode::kDone);
  // No boot HELLO this time, so: CONNECT 49, GET_STATUS 50, START 51 -- and the controller's
  // last executed command was (START, 51).
  const auto more = make_codes(40, 18);
  RecordingObserver obs2;
  SimHarness* s = &sim;
  s->executed.clear();
  StreamSession second(Job{more, 0, 1.25}, options_with_seq(49), sim, obs2);
  sim.run(second, 60'000);
  ASSERT_EQ(second.outcome().code, ExitCode::kDone) << second.outcome().message;
  EXPECT_TRUE(obs2.saw_notice("reissue"));
  expect_exactly_once(sim.executed, more);
}

TEST(SessionSim, ResumeFromStartsTheControllerAtThatIndex) {
  SimHarness sim(19);
  const auto codes = make_codes(200, 19);
  RecordingObserver obs;
  StreamSession s(Job{codes, 120, 1.25}, options_with_seq(1), sim, obs);
  sim.run(s, 60'000);
  ASSERT_EQ(s.outcome().code, ExitCode::kDone) << s.outcome().message;
  expect_exactly_once(sim.executed, codes, 120);
}

}  // namespace
}  // namespace autoseal::sender
