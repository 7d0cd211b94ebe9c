// StreamSession against the real firmware core (sim::SimMachine) on a faulty line and through
// controller resets: seeded sweeps of a lossy line, of chaos (cuts and a user pausing at random)
// and of a reset at a random index, each ending with every index executed exactly once.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "session_sim_checks.h"

namespace autoseal::sender {
namespace {

using testing::job_of;
using testing::make_codes;
using testing::RecordingObserver;
using testing::SimHarness;

class SessionSimLossy : public ::testing::TestWithParam<uint64_t> {};

TEST_P(SessionSimLossy, ExactlyOnceInOrderWithFaultsBothWays) {
  const uint64_t seed = GetParam();
  SimHarness sim(seed);
  sim.make_lossy();  // for the job: prepared() homes and travels to the start on a clean line
  const auto codes = make_codes(1500, seed);
  ChaosLog obs(sim);
  const Job job = job_of(codes, 0, 1.25);
  StreamSession s(job, prepared(sim, job, static_cast<uint8_t>(seed * 37)), sim, obs);
  sim.run(s, 400'000);
  ASSERT_TRUE(s.finished());
  ASSERT_EQ(s.outcome().code, ExitCode::kDone) << s.outcome().message << "\n" << obs.text;
  expect_exactly_once(sim.executed, codes);
  EXPECT_GT(s.stats().rewinds + s.stats().timeouts, 0u) << "the faults must have bitten";
  EXPECT_GT(s.stats().invalid_frames, 0u);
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
  sim.make_lossy();  // for the job: prepared() homes and travels to the start on a clean line
  const auto codes = make_codes(600, seed + 1000);
  ChaosLog obs(sim);
  const Job job = job_of(codes, 0, 1.25);
  StreamSession s(job, prepared(sim, job, static_cast<uint8_t>(seed * 11)), sim, obs);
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
  const Job job = job_of(codes, 0, 1.25);
  StreamSession first(job, prepared(sim, job, 3), sim, obs);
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

  // The reset lost the homing. The user resumes where sealsend said, as sealsend's resume
  // command does: home again, travel to the start of code `reported`, then the job.
  EXPECT_FALSE(sim.machine().controller().homed());
  const Job rest = job_of(codes, reported, 1.25);
  StreamSession second(rest, prepared(sim, rest, 90), sim, obs);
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
  const Job job = job_of(codes, 0, 1.25);
  StreamSession s(job, prepared(sim, job, 11), sim, obs);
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
  const Job job = job_of(codes, 0, 1.25);
  StreamSession first(job, prepared(sim, job, static_cast<uint8_t>(seed * 13)), sim, obs);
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
  // Homed is lost on a reset: home again and travel to code `truth`'s start (on a clean line),
  // then the rest of the job on the lossy line.
  ChaosLog obs2(sim);
  const Job rest = job_of(codes, truth, 1.25);
  StreamSession second(rest, prepared(sim, rest, static_cast<uint8_t>(seed * 13 + 100)), sim, obs2);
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

}  // namespace
}  // namespace autoseal::sender
