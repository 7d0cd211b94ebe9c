// The sealsend tests of tests/sender, against the real image: the sealsend program streams to
// `sealsim --firmware sealfw.elf` over a real pseudo-tty (process.h: every child killed and reaped
// on every path, every wait bounded). The image's 500 ms link watchdog runs in simulated time, so
// at --speed K it is 500/K ms of wall time against sealsend's 100 ms heartbeats. --speed 2 leaves
// 250 ms: a lost heartbeat is survived, as on the real robot. (At --speed 4, 125 ms, nearly every
// lost heartbeat stopped the image into HOLD, and the test exercised hold-and-resume more than
// streaming.) simavr reaches about 3-4x real time on one core, so 2x also holds on a busy machine.
#include <gtest/gtest.h>
#include <signal.h>
#include <stdlib.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <random>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "autoseal/core/controller_config.h"
#include "sealsend_harness.h"

namespace autoseal::hil {
namespace {

using namespace autoseal::sender::testing;

const std::string kImage = SEALFW_ELF;
const std::string kSpeed = "2";

// Codes for the exactly-once test under faults. The host test runs 10,000; the image in simavr
// runs at 2x real time and ~65-95 ms of simulated time per code, so 10,000 codes would take
// 6 minutes of wall time for this test alone. 1,500 codes (~60 s) still refill the image's queue
// several times, with hundreds of corrupted, dropped and duplicated bytes each way.
constexpr size_t kFaultJobCodes = 1500;

// sealsim --firmware in the background on its pty: the image in simavr is the controller.
class FirmwareSealsim : public sender::testing::Sealsim {
 public:
  FirmwareSealsim(const TempDir& dir, std::vector<std::string> args)
      // Powered up near machine zero: homing and the travel to the job's start take ~15 s of
      // simulated time instead of ~45 s from mid-table, at the image's --speed 2.
      : Sealsim(dir, std::move(args), {"--firmware", kImage, "--speed", kSpeed, "--power-up", "20,20"}) {}
};

// sealsim --firmware's own errors: one line naming the problem, exit 2, in bounded time.
struct SimRun {
  std::optional<int> code;
  std::string err;
};
SimRun run_sealsim(const TempDir& dir, const std::vector<std::string>& args) {
  std::vector<std::string> argv = {kSealsim};
  argv.insert(argv.end(), args.begin(), args.end());
  Child child(argv, dir.file("sim_cli.out"), dir.file("sim_cli.err"));
  SimRun r;
  r.code = child.wait(seconds(10));
  r.err = child.errors();
  return r;
}

TEST(HilSealsim, FirmwareOptionErrorsAreClear) {
  TempDir dir("sealsend_hil");
  SimRun r = run_sealsim(dir, {"--firmware", dir.file("nope.elf")});
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(contains(r.err, "nope.elf: no such file")) << r.err;
  std::ofstream(dir.file("text.elf")) << "not an image\n";
  r = run_sealsim(dir, {"--firmware", dir.file("text.elf")});
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(contains(r.err, "not a sealfw image")) << r.err;
  std::ofstream(dir.file("c.cfg")) << "motor.supply_v = 24\ncontroller.kp_q8 = 100\n";
  r = run_sealsim(dir, {"--firmware", kImage, "--config", dir.file("c.cfg")});
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(contains(r.err, "compiled into the image")) << r.err;
  EXPECT_TRUE(contains(r.err, "c.cfg:2: controller.kp_q8")) << r.err;
  r = run_sealsim(dir, {"--hang-at-index", "5"});
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(contains(r.err, "--hang-at-index needs --firmware")) << r.err;
}

TEST(HilSealsend, CodesExactlyOnceWithFaultsInBothDirections) {
  TempDir dir("sealsend_hil");
  const auto codes = write_codes(dir.file("job.txt"), kFaultJobCodes, 42);
  FirmwareSealsim sim(dir, {"--seed", "42", "--trace", dir.file("trace.csv"), "--exit-after-job",
                    "--rx-corrupt", "1e-3", "--tx-corrupt", "1e-3", "--rx-drop", "0.01",
                    "--tx-drop", "0.01", "--rx-duplicate", "1e-3", "--tx-duplicate", "1e-3",
                    "--rx-garbage-rate", "0.2", "--tx-garbage-rate", "0.2"});
  const SendResult r =
      run_sealsend(dir, {"--port", sim.pty(), "--json", "--home", dir.file("job.txt")}, seconds(200));
  // --exit-after-job: sealsim ends by itself once its last replies have reached sealsend. After
  // a failed job it would not: stop it (SIGTERM) so that its stats and trace are written.
  const std::optional<int> sim_code = r.code == 0 ? sim.wait(seconds(15)) : std::nullopt;
  const std::string stats = sim.stop();
  ASSERT_EQ(r.code, 0) << r.err << "\n" << stats;
  EXPECT_EQ(sim_code, 0) << stats;
  const auto summary = summary_of(r.out);
  EXPECT_EQ(summary.value("done_index", 0u), kFaultJobCodes);
  EXPECT_GT(summary.value("invalid_frames", 0u), 0u) << "the faults must have bitten";
  EXPECT_FALSE(contains(stats, "injected to controller: corrupted 0, dropped 0")) << stats;
  EXPECT_FALSE(contains(stats, "injected to host:       corrupted 0, dropped 0")) << stats;
  EXPECT_TRUE(contains(stats, "MCU boots:           1 ")) << "no reset on the way\n" << stats;
  const auto trace = read_trace(dir.file("trace.csv"));
  ASSERT_EQ(trace.size(), codes.size()) << stats;
  for (size_t i = 0; i < trace.size(); ++i) {
    ASSERT_EQ(trace[i].index, i) << "trace row " << i;
    ASSERT_EQ(trace[i].code, codes[i]) << "index " << i;
    ASSERT_EQ(trace[i].session, trace[0].session);
  }
  std::printf("%zu codes exactly once through the image in %.1f s wall\n%s", codes.size(), r.seconds,
              stats.c_str());
}

TEST(HilSealsend, ResetMidJobIsExit6AndResumeFromCompletesWithNoIndexTwice) {
  TempDir dir("sealsend_hil");
  const auto codes = write_codes(dir.file("job.txt"), 400, 7);
  const uint32_t reset_at = 150;
  FirmwareSealsim sim(dir, {"--seed", "7", "--reset-at-index", std::to_string(reset_at), "--trace",
                    dir.file("trace.csv")});
  const SendResult first =
      run_sealsend(dir, {"--port", sim.pty(), "--json", "--home", dir.file("job.txt")}, seconds(240));
  ASSERT_EQ(first.code, 6) << first.err;
  const auto summary = summary_of(first.out);
  EXPECT_TRUE(contains(first.err, "reset")) << first.err;
  EXPECT_LE(summary.value("done_index", 0u), reset_at);
  EXPECT_GE(summary.value("acked_index", 0u), reset_at);
  const SendResult second = run_sealsend(
      dir, {"--port", sim.pty(), "--json", "--home", "--resume-from", std::to_string(reset_at), dir.file("job.txt")},
      seconds(240));
  ASSERT_EQ(second.code, 0) << second.err;
  sim.stop();
  const auto trace = read_trace(dir.file("trace.csv"));
  expect_each_index_once(trace, codes);
  EXPECT_NE(trace.front().session, trace.back().session);
}

// The Mega's DTR auto-reset on the image: a second sealsend finds the same session (sealsend
// left HUPCL cleared); after a program closed the port with HUPCL set, the next open resets the
// image, which reports the reset pin (EXTRF) as the cause.
TEST(HilSealsend, OnlyAnOpenAfterAHangUpResetsTheImage) {
  TempDir dir("sealsend_hil");
  write_codes(dir.file("job.txt"), 20, 25);
  FirmwareSealsim sim(dir, {"--seed", "25"});
  std::vector<Hello> hellos;
  const auto run_job = [&] {
    const SendResult r = run_sealsend(dir, {"--port", sim.pty(), "--json", "--home", dir.file("job.txt")}, seconds(240));
    EXPECT_EQ(r.code, 0) << r.err;
    const auto hello = hello_of(r.out);
    EXPECT_TRUE(hello.has_value()) << r.out;
    hellos.push_back(hello.value_or(Hello{}));
  };
  run_job();
  run_job();
  ASSERT_TRUE(open_and_close_with_hupcl(sim.pty()));
  run_job();
  // (Not before the hang-up: sealsim reads HUPCL when it sees a close, and a second program that
  // opened and set it within the same simulated millisecond would hide the first one's setting.)
  EXPECT_EQ(hupcl_on(sim.pty()), std::optional<bool>(false)) << "sealsend left HUPCL set";
  const std::string stats = sim.stop();
  ASSERT_EQ(hellos.size(), 3u);
  EXPECT_EQ(hellos[1].session_id, hellos[0].session_id) << stats;
  EXPECT_NE(hellos[2].session_id, hellos[0].session_id) << stats;
  EXPECT_EQ(hellos[2].reset_cause, "external reset");
  // The last look may come too late for the count of opens.
  EXPECT_TRUE(contains(stats, "resets on open:      1 of ")) << stats;
}

TEST(HilSealsend, CtrlCMidJobAbortsWithMotorsOffAndExits130) {
  TempDir dir("sealsend_hil");
  write_codes(dir.file("job.txt"), 3000, 9);
  FirmwareSealsim sim(dir, {"--seed", "9", "--trace", dir.file("trace.csv")});
  uint32_t done = 0;
  const SendResult r = ctrl_c_mid_job(dir, sim.pty(), 3000, seconds(4), &done);
  ASSERT_EQ(r.code, 130);
  std::this_thread::sleep_for(seconds(1));
  const std::string stats = sim.stop();
  // The H-bridge outputs of the image, as the harness reads them from the pins.
  EXPECT_TRUE(contains(stats, "drive at exit:       x 0, y 0")) << stats;
  EXPECT_EQ(read_trace(dir.file("trace.csv")).size(), done) << "nothing ran after the abort";
}

TEST(HilSealsend, WatchdogResetMidJobIsSeenAsAControllerReset) {
  TempDir dir("sealsend_hil");
  write_codes(dir.file("job.txt"), 400, 21);
  FirmwareSealsim sim(dir, {"--seed", "21", "--hang-at-index", "120", "--trace", dir.file("trace.csv")});
  const SendResult r =
      run_sealsend(dir, {"--port", sim.pty(), "--json", "--home", dir.file("job.txt")}, seconds(240));
  const std::string stats = sim.stop();
  ASSERT_EQ(r.code, 6) << r.err << "\n" << stats;
  EXPECT_TRUE(contains(r.err, "reset")) << r.err;
  // The image hangs in the main-loop pass after the one that completed code 119. That pass may
  // have completed a few codes together (a carriage that cut a sharp turn of this random path
  // reaches the next code's point first: both are done), at most the reference's codes ahead.
  const uint32_t last_possible = 119u + core::ControllerConfig{}.max_codes_ahead;
  EXPECT_LE(summary_of(r.out).value("done_index", 0u), last_possible + 1);
  EXPECT_TRUE(contains(stats, "hangs injected:      1")) << stats;
  EXPECT_TRUE(contains(stats, "MCU boots:           2 ")) << "the AVR watchdog reset it\n" << stats;
  EXPECT_TRUE(contains(stats, "drive at exit:       x 0, y 0")) << stats;
  const auto trace = read_trace(dir.file("trace.csv"));
  ASSERT_FALSE(trace.empty());
  EXPECT_GE(trace.back().index, 119u);
  EXPECT_LE(trace.back().index, last_possible) << "the hung image executed nothing more";
}

TEST(HilSealsend, EstopMidJobIsAControllerFaultNamedEmergencyStop) {
  TempDir dir("sealsend_hil");
  write_codes(dir.file("job.txt"), 400, 23);
  FirmwareSealsim sim(dir, {"--seed", "23", "--estop-at-index", "100", "--trace", dir.file("trace.csv")});
  const SendResult r =
      run_sealsend(dir, {"--port", sim.pty(), "--json", "--home", dir.file("job.txt")}, seconds(240));
  const std::string stats = sim.stop();
  ASSERT_EQ(r.code, 4) << r.err << "\n" << stats;
  EXPECT_TRUE(contains(r.err, "emergency stop")) << r.err;
  EXPECT_TRUE(contains(stats, "drive at exit:       x 0, y 0")) << stats;
  EXPECT_TRUE(contains(stats, "[emergency stop]")) << stats;
}

// Output that nobody reads while the job runs (stdout and stderr each into a one-page pipe read
// only afterwards, see sealsend_harness.h): the image's link watchdog never stops the job. 600
// codes take about 25 s of wall time at --speed 2, long enough for -v to overflow sealsend's
// output queue; the wait allows for a sanitizer build that reaches a fraction of --speed.
TEST(HilSealsend, JsonOutputNobodyReadsChangesNothingTheImageDoes) {
  TempDir dir("sealsend_hil");
  const auto codes = write_codes(dir.file("job.txt"), 600, 41);
  FirmwareSealsim sim(dir, {"--seed", "41", "--trace", dir.file("trace.csv")});
  expect_unread_output_changed_nothing(dir, sim, {"--json"}, codes, seconds(200));
}

TEST(HilSealsend, VerboseOutputNobodyReadsIsDroppedAndCountedNeverTheJob) {
  TempDir dir("sealsend_hil");
  const auto codes = write_codes(dir.file("job.txt"), 600, 42);
  FirmwareSealsim sim(dir, {"--seed", "42", "--trace", dir.file("trace.csv")});
  EXPECT_GT(expect_unread_output_changed_nothing(dir, sim, {"-v"}, codes, seconds(200)), 0u);
}

}  // namespace
}  // namespace autoseal::hil
