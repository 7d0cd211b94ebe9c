// sealsend as the user runs it: bad input (each with its message and exit code, in bounded time),
// and real jobs against sealsim over a real pseudo-tty: 10,000 codes exactly once under faults in
// both directions, reset and --resume-from, Ctrl-C, a silent controller, a geometry mismatch, and
// output that nobody reads while the job runs.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <stdlib.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "autoseal/sim/reference_paths.h"
#include "foreign_board.h"
#include "sealsend_harness.h"

namespace autoseal::sender::testing {
namespace {

// --- bad input ----------------------------------------------------------------------------------

TEST(SealsendCli, HelpDocumentsEveryExitCodeAndOption) {
  TempDir dir;
  const SendResult r = run_sealsend(dir, {"--help"}, seconds(10));
  ASSERT_EQ(r.code, 0);
  for (const char* word : {"--port", "--baud", "--resume-from", "--dry-run", "--list", "--json",
                           "--verbose", "--clear-fault", "SIGUSR1", "SIGUSR2", "Exit codes",
                           "    0  done", "    2  usage", "    3  port", "    4  controller fault",
                           "    5  link lost", "    6  controller reset", "  130  aborted"}) {
    EXPECT_TRUE(contains(r.out, word)) << "missing from --help: " << word;
  }
}

TEST(SealsendCli, MissingFileIsExit2NamingTheFile) {
  TempDir dir;
  const SendResult r = run_sealsend(dir, {"--dry-run", dir.file("nope.txt")}, seconds(10));
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(contains(r.err, "nope.txt")) << r.err;
  EXPECT_TRUE(contains(r.err, "cannot open")) << r.err;
}

TEST(SealsendCli, EmptyFileIsExit2) {
  TempDir dir;
  write_text(dir.file("empty.txt"), "");
  const SendResult r = run_sealsend(dir, {"--port", "/dev/null", dir.file("empty.txt")}, seconds(10));
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(contains(r.err, "no direction codes")) << r.err;
}

TEST(SealsendCli, ANineOnLineFourNamesLineFour) {
  TempDir dir;
  write_text(dir.file("nine.txt"), "# format: autoseal-codes 1\n3\n4\n9\n2\n");
  const SendResult r = run_sealsend(dir, {"--dry-run", dir.file("nine.txt")}, seconds(10));
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(contains(r.err, "nine.txt:4:")) << r.err;
}

TEST(SealsendCli, ALetterOnLineThreeNamesLineThree) {
  TempDir dir;
  write_text(dir.file("letter.txt"), "1\n2\nx\n4\n");
  const SendResult r = run_sealsend(dir, {"--port", "/dev/null", dir.file("letter.txt")}, seconds(10));
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(contains(r.err, "letter.txt:3:")) << r.err;
}

TEST(SealsendCli, ResumeFromPastTheEndIsExit2) {
  TempDir dir;
  write_codes(dir.file("c.txt"), 10, 1);
  const SendResult r = run_sealsend(dir, {"--dry-run", "--resume-from", "10", dir.file("c.txt")}, seconds(10));
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(contains(r.err, "--resume-from 10")) << r.err;
}

TEST(SealsendCli, NoPortIsAUsageError) {
  TempDir dir;
  write_codes(dir.file("c.txt"), 10, 1);
  const SendResult r = run_sealsend(dir, {dir.file("c.txt")}, seconds(10));
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(contains(r.err, "--port is required")) << r.err;
}

TEST(SealsendCli, DryRunChecksTheFileAndShowsTheFramesWithoutAPort) {
  TempDir dir;
  write_text(dir.file("five.txt"), "# format: autoseal-codes 1\n# step_mm: 1.25\n3\n3\n2\n3\n4\n");
  const SendResult r = run_sealsend(dir, {"--dry-run", "--here", dir.file("five.txt")}, seconds(10));
  ASSERT_EQ(r.code, 0) << r.err;
  // The CODES frame of docs/protocol.md's worked example (seq 2 there and here).
  EXPECT_TRUE(contains(r.out, "04 03 02 08 01 01 01 07 05 33 23 40 41 60 00")) << r.out;
  EXPECT_TRUE(contains(r.out, "nothing was sent"));
}

// libserialport's real listing of this machine's ports (nothing is opened): the JSON names each
// port and whether it looks like the controller, and the plain list has a line per port.
TEST(SealsendCli, ListShowsThisMachinesPortsInBothForms) {
  TempDir dir;
  const SendResult json = run_sealsend(dir, {"--list", "--json"}, seconds(10));
  ASSERT_EQ(json.code, 0) << json.err;
  const auto event = nlohmann::json::parse(json.out, nullptr, false);
  ASSERT_TRUE(event.is_object()) << json.out;
  EXPECT_EQ(event.value("event", ""), "ports");
  ASSERT_TRUE(event["ports"].is_array()) << json.out;
  const SendResult plain = run_sealsend(dir, {"--list"}, seconds(10));
  ASSERT_EQ(plain.code, 0) << plain.err;
  if (event["ports"].empty()) {
    EXPECT_TRUE(contains(plain.out, "no serial ports found")) << plain.out;
  }
  for (const auto& port : event["ports"]) {
    ASSERT_TRUE(port["likely_controller"].is_boolean()) << port.dump();
    EXPECT_TRUE(contains(plain.out, port.value("name", "?"))) << plain.out;
  }
}

TEST(SealsendCli, APortThatDoesNotExistIsExit3) {
  TempDir dir;
  write_codes(dir.file("c.txt"), 10, 1);
  const SendResult r = run_sealsend(dir, {"--port", dir.file("ttyNOPE"), dir.file("c.txt")}, seconds(10));
  EXPECT_EQ(r.code, 3);
  EXPECT_TRUE(contains(r.err, "ttyNOPE")) << r.err;
  EXPECT_LT(r.seconds, 2.0);
}

TEST(SealsendCli, APortWhereNothingAnswersIsExit3AfterTheConnectTimeout) {
  TempDir dir;
  write_codes(dir.file("c.txt"), 10, 1);
  const int master = ::posix_openpt(O_RDWR | O_NOCTTY);  // nobody reads or answers
  ASSERT_GE(master, 0);
  ASSERT_EQ(::grantpt(master), 0);
  ASSERT_EQ(::unlockpt(master), 0);
  const std::string slave = ::ptsname(master);
  const SendResult r = run_sealsend(dir, {"--port", slave, dir.file("c.txt")}, seconds(15));
  ::close(master);
  EXPECT_EQ(r.code, 3);
  EXPECT_TRUE(contains(r.err, "no controller answered")) << r.err;
  EXPECT_GE(r.seconds, 2.9);
  EXPECT_LT(r.seconds, 6.0);
}

TEST(SealsendCli, ABoardRunningGrblIsNamedWithHowToFlashAutoseal) {
  TempDir dir;
  write_codes(dir.file("c.txt"), 10, 1);
  ForeignBoard grbl(ForeignBoard::Plays::kGrbl);
  ASSERT_FALSE(grbl.port().empty());
  const SendResult r = run_sealsend(dir, {"--port", grbl.port(), dir.file("c.txt")}, seconds(15));
  EXPECT_EQ(r.code, 3);
  EXPECT_TRUE(grbl.answered());
  EXPECT_TRUE(contains(r.err, "not the autoseal controller: GRBL (\"Grbl 1.1h ['$' for help]\")")) << r.err;
  EXPECT_TRUE(contains(r.err, "--target flash")) << r.err;
  EXPECT_FALSE(contains(r.err, "no controller answered")) << r.err;
}

TEST(SealsendCli, ABootloaderAnsweringTheQuestionIsNamedWithHowToFlashAutoseal) {
  TempDir dir;
  ForeignBoard bootloader(ForeignBoard::Plays::kStk500v2Bootloader);
  ASSERT_FALSE(bootloader.port().empty());
  const SendResult r = run_sealsend(dir, {"where", "--port", bootloader.port()}, seconds(15));
  EXPECT_EQ(r.code, 3);
  EXPECT_TRUE(bootloader.answered()) << "sealsend asked with an STK500v2 sign-on";
  EXPECT_TRUE(contains(r.err, "not the autoseal controller: an STK500v2 bootloader")) << r.err;
  EXPECT_TRUE(contains(r.err, "--target flash")) << r.err;
}

// --- against sealsim ----------------------------------------------------------------------------

TEST(SealsendSim, TenThousandCodesExactlyOnceWithFaultsInBothDirections) {
  TempDir dir;
  const auto codes = write_codes(dir.file("job.txt"), 10000, 42);
  Sealsim sim(dir, {"--speed", "50", "--seed", "42", "--trace", dir.file("trace.csv"),
                    "--rx-corrupt", "1e-3", "--tx-corrupt", "1e-3", "--rx-drop", "0.01",
                    "--tx-drop", "0.01", "--rx-duplicate", "1e-3", "--tx-duplicate", "1e-3",
                    "--rx-garbage-rate", "2.5", "--tx-garbage-rate", "2.5"});  // per wall-clock second
  const SendResult r = run_sealsend(dir, {"--port", sim.pty(), "--json", "--home", dir.file("job.txt")}, seconds(240));
  AUTOSEAL_SKIP_WITHOUT_HOMING(r);
  const std::string stats = sim.stop();
  ASSERT_EQ(r.code, 0) << r.err << "\n" << stats;
  const auto summary = summary_of(r.out);
  EXPECT_EQ(summary.value("done_index", 0u), 10000u);
  EXPECT_GT(summary.value("invalid_frames", 0u), 0u) << "the faults must have bitten";
  EXPECT_GT(summary.value("rewinds", 0u) + summary.value("timeouts", 0u), 0u);
  // sealsim really injected faults both ways.
  EXPECT_FALSE(contains(stats, "injected to controller: corrupted 0, dropped 0")) << stats;
  EXPECT_FALSE(contains(stats, "injected to host:       corrupted 0, dropped 0")) << stats;
  const auto trace = read_trace(dir.file("trace.csv"));
  ASSERT_EQ(trace.size(), codes.size());
  for (size_t i = 0; i < trace.size(); ++i) {
    ASSERT_EQ(trace[i].index, i) << "trace row " << i;
    ASSERT_EQ(trace[i].code, codes[i]) << "index " << i;
    ASSERT_EQ(trace[i].session, trace[0].session);
  }
}

// The benchmark's closed contour, 640 codes (the 1016-code one needs 500 mm of Y travel), as a
// CODES.txt whose path lies 20 mm inside the default travel.
void write_contour(const std::string& path) {
  const auto codes = sim::closed_contour(640);
  int32_t min_x = 0, min_y = 0;
  for (const auto& p : sim::lattice_points(codes)) {
    min_x = std::min(min_x, p.x);
    min_y = std::min(min_y, p.y);
  }
  std::ostringstream text;
  text << "# format: autoseal-codes 1\n# step_mm: 1.25\n# start_machine_mm: " << (20 - min_x * 1.25) << " "
       << (20 - min_y * 1.25) << "\n";
  for (DirectionCode c : codes) text << static_cast<int>(to_value(c)) << "\n";
  write_text(path, text.str());
}

// sealsim's "cycle time: X s (last job)".
double cycle_time_s(const std::string& stats) {
  const size_t at = stats.find("cycle time:");
  return at == std::string::npos ? -1.0 : std::stod(stats.substr(at + 11));
}

TEST(SealsendSim, DryRunPredictsTheJobsTimeWithinTwoPercentOfTheRun) {
  TempDir dir;
  write_contour(dir.file("contour.txt"));
  const SendResult dry = run_sealsend(dir, {"--dry-run", "--json", dir.file("contour.txt")}, seconds(20));
  ASSERT_EQ(dry.code, 0) << dry.err;
  nlohmann::json predicted;
  for (const auto& e : json_lines(dry.out)) {
    if (e.value("event", "") == "dry_run") predicted = e["predicted"];
  }
  ASSERT_TRUE(predicted.is_object()) << dry.out;
  EXPECT_EQ(predicted.value("settings", ""), "the default settings");
  EXPECT_TRUE(predicted.value("closed", false));
  const double predicted_s = predicted.value("time_s", 0.0);
  // The bead's figures, against nominal.
  EXPECT_GT(predicted.value("bead_cv", 0.0), 0.0);
  EXPECT_GT(predicted.value("bead_min_ratio", 0.0), 0.0);
  EXPECT_LE(predicted.value("bead_min_ratio", 2.0), 1.0);
  EXPECT_GE(predicted.value("bead_max_ratio", 0.0), 1.0);

  Sealsim sim(dir, {"--speed", "20", "--seed", "3"});
  const SendResult run = run_sealsend(dir, {"--port", sim.pty(), "--home", dir.file("contour.txt")}, seconds(120));
  AUTOSEAL_SKIP_WITHOUT_HOMING(run);
  const std::string stats = sim.stop();
  ASSERT_EQ(run.code, 0) << run.err << "\n" << stats;
  const double real_s = cycle_time_s(stats);
  ASSERT_GT(real_s, 10.0) << stats;
  EXPECT_NEAR(predicted_s, real_s, 0.02 * real_s) << "predicted " << predicted_s << " s, ran " << real_s << " s";
  std::printf("predicted %.3f s, ran %.3f s on sealsim\n", predicted_s, real_s);

  // A slower cruise from a settings file (as `sealsend config save` writes one) is predicted
  // slower; --settings without --dry-run is refused.
  write_text(dir.file("slow.cfg"), "cruise_speed_q8 1024\n");
  const SendResult slow = run_sealsend(dir, {"--dry-run", "--json", "--settings", dir.file("slow.cfg"),
                                             dir.file("contour.txt")}, seconds(20));
  ASSERT_EQ(slow.code, 0) << slow.err;
  double slow_s = 0;
  for (const auto& e : json_lines(slow.out)) {
    if (e.value("event", "") == "dry_run") slow_s = e["predicted"].value("time_s", 0.0);
  }
  EXPECT_GT(slow_s, 1.8 * predicted_s);
  const SendResult refused = run_sealsend(dir, {"--settings", dir.file("slow.cfg"), dir.file("contour.txt")}, seconds(10));
  EXPECT_EQ(refused.code, 2);
  EXPECT_TRUE(contains(refused.err, "--settings is the prediction's")) << refused.err;
  write_text(dir.file("bad.cfg"), "cruise_speed_q8 99999999\n");
  const SendResult bad = run_sealsend(dir, {"--dry-run", "--settings", dir.file("bad.cfg"), dir.file("contour.txt")}, seconds(10));
  EXPECT_EQ(bad.code, 2);
  EXPECT_TRUE(contains(bad.err, "bad.cfg:1")) << bad.err;
  // Each value in range, but no lattice step in counts: the set is refused as a whole.
  write_text(dir.file("apart.cfg"), "counts_per_rev 4\nlead_um 65535\nstep_um 1\n");
  const SendResult apart = run_sealsend(dir, {"--dry-run", "--settings", dir.file("apart.cfg"), dir.file("contour.txt")}, seconds(10));
  EXPECT_EQ(apart.code, 2);
  EXPECT_TRUE(contains(apart.err, "apart.cfg: the settings do not go together")) << apart.err;
}

TEST(SealsendSim, ResetMidJobReportsTheIndexAndResumeFromCompletesWithNoIndexTwice) {
  TempDir dir;
  const auto codes = write_codes(dir.file("job.txt"), 800, 7);
  Sealsim sim(dir, {"--speed", "20", "--seed", "7", "--reset-at-index", "300", "--trace",
                    dir.file("trace.csv")});
  const SendResult first = run_sealsend(dir, {"--port", sim.pty(), "--json", "--home", dir.file("job.txt")}, seconds(60));
  AUTOSEAL_SKIP_WITHOUT_HOMING(first);
  ASSERT_EQ(first.code, 6) << first.err;
  const auto summary = summary_of(first.out);
  const uint32_t reported = summary.value("done_index", 0u);
  const uint32_t acked = summary.value("acked_index", 0u);
  EXPECT_TRUE(contains(first.err, "reset")) << first.err;
  EXPECT_TRUE(contains(first.err, "--resume-from " + std::to_string(reported))) << first.err;
  // The reset came when code 300 was due: codes 0..299 ran. The rebooted controller's HELLO
  // says so, and sealsend reports exactly that; the user resumes where it says.
  std::this_thread::sleep_for(milliseconds(300));
  const uint32_t truth = 300;
  EXPECT_EQ(reported, truth);
  EXPECT_GE(acked, truth);
  const SendResult second = run_sealsend(
      dir, {"--port", sim.pty(), "--json", "--home", "--resume-from", std::to_string(reported), dir.file("job.txt")},
      seconds(60));
  ASSERT_EQ(second.code, 0) << second.err;
  sim.stop();
  const auto trace = read_trace(dir.file("trace.csv"));
  expect_each_index_once(trace, codes);
  // In order within each session, and two sessions.
  for (size_t i = 1; i < trace.size(); ++i) {
    if (trace[i].session == trace[i - 1].session) {
      ASSERT_EQ(trace[i].index, trace[i - 1].index + 1);
    }
  }
  EXPECT_NE(trace.front().session, trace.back().session);
}

TEST(SealsendSim, CtrlCMidJobAbortsConfirmsMotorsOffAndExits130) {
  TempDir dir;
  write_codes(dir.file("job.txt"), 3000, 9);
  Sealsim sim(dir, {"--speed", "10", "--seed", "9", "--trace", dir.file("trace.csv")});
  uint32_t done = 0;
  const SendResult r = ctrl_c_mid_job(dir, sim.pty(), 3000, seconds(2), &done);
  AUTOSEAL_SKIP_WITHOUT_HOMING(r);
  ASSERT_EQ(r.code, 130);
  // Nothing runs after the abort: the trace does not grow while we wait.
  std::this_thread::sleep_for(seconds(1));
  sim.stop();
  const auto trace = read_trace(dir.file("trace.csv"));
  EXPECT_EQ(trace.size(), done) << "the ABORT's ACK names where the motors stopped";
}

TEST(SealsendSim, AControllerThatFallsSilentMidJobIsExit5InBoundedTime) {
  TempDir dir;
  write_codes(dir.file("job.txt"), 3000, 11);
  Sealsim sim(dir, {"--speed", "10", "--seed", "11", "--trace", dir.file("trace.csv")});
  SendResult r;
  double stopped_at = 0;
  r = run_sealsend(dir, {"--port", sim.pty(), "--home", dir.file("job.txt")}, seconds(60),
                   [&](Child& child) {
                     const auto t0 = std::chrono::steady_clock::now();
                     if (!wait_for_trace(dir.file("trace.csv"), 1, seconds(30), &child)) return;
                     std::this_thread::sleep_for(seconds(1));
                     stopped_at = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
                     sim.signal(SIGSTOP);
                   });
  sim.signal(SIGCONT);
  AUTOSEAL_SKIP_WITHOUT_HOMING(r);
  EXPECT_EQ(r.code, 5) << r.err;
  EXPECT_TRUE(contains(r.err, "link lost")) << r.err;
  EXPECT_LT(r.seconds - stopped_at, 2.0 + 1.0 + 1.5);
}

TEST(SealsendSim, AStepGeometryMismatchIsRefusedWithAnExplanation) {
  TempDir dir;
  write_codes(dir.file("job.txt"), 100, 12, 1.0);
  Sealsim sim(dir, {"--speed", "10", "--seed", "12", "--trace", dir.file("trace.csv")});
  const SendResult r = run_sealsend(dir, {"--port", sim.pty(), dir.file("job.txt")}, seconds(15));
  sim.stop();
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_TRUE(contains(r.err, "step geometry mismatch")) << r.err;
  EXPECT_TRUE(contains(r.err, "Nothing was sent")) << r.err;
  EXPECT_TRUE(read_trace(dir.file("trace.csv")).empty());
  EXPECT_FALSE(contains(r.err, "travelling")) << "refused before anything moved";
}

TEST(SealsendSim, SignalsPauseAndResumeTheJob) {
  TempDir dir;
  write_codes(dir.file("job.txt"), 400, 13);
  Sealsim sim(dir, {"--speed", "10", "--seed", "13", "--trace", dir.file("trace.csv")});
  const std::string trace = dir.file("trace.csv");
  const SendResult r = run_sealsend(dir, {"--port", sim.pty(), "--json", "--home", dir.file("job.txt")}, seconds(60),
                             [&trace](Child& child) {
                               if (!wait_for_trace(trace, 1, seconds(30), &child)) return;
                               child.signal(SIGUSR1);
                               std::this_thread::sleep_for(seconds(2));
                               child.signal(SIGUSR2);
                             });
  sim.stop();
  AUTOSEAL_SKIP_WITHOUT_HOMING(r);
  ASSERT_EQ(r.code, 0) << r.err;
  bool paused = false, resumed = false, held = false;
  for (const auto& e : json_lines(r.out)) {
    if (!e.is_object()) continue;
    if (e.value("kind", "") == "pause") paused = true;
    if (e.value("kind", "") == "resume") resumed = true;
    if (e.value("event", "") == "status" && e.value("state", "") == "HOLD") held = true;
  }
  EXPECT_TRUE(paused);
  EXPECT_TRUE(resumed);
  EXPECT_TRUE(held);
  EXPECT_EQ(read_trace(dir.file("trace.csv")).size(), 400u);
}

// --- output nobody reads (issue 9) -------------------------------------------------------------
// stdout and stderr each into a one-page pipe that is read only after the job: a paused pager.
// Before the output queue, sealsend blocked in write() inside its I/O loop, its heartbeats
// stopped and the controller's link watchdog stopped the carriage mid-job.

TEST(SealsendSim, JsonOutputNobodyReadsChangesNothingTheRobotDoes) {
  TempDir dir;
  const auto codes = write_codes(dir.file("job.txt"), 1500, 31);
  Sealsim sim(dir, {"--speed", "10", "--seed", "31", "--trace", dir.file("trace.csv")});
  const SendResult homed = run_sealsend(dir, {"--port", sim.pty(), "home"}, seconds(60));
  AUTOSEAL_SKIP_WITHOUT_HOMING(homed);
  expect_unread_output_changed_nothing(dir, sim, {"--json"}, codes, seconds(60));
}

TEST(SealsendSim, VerboseOutputNobodyReadsIsDroppedAndCountedNeverTheJob) {
  TempDir dir;
  const auto codes = write_codes(dir.file("job.txt"), 2500, 32);
  Sealsim sim(dir, {"--speed", "10", "--seed", "32", "--trace", dir.file("trace.csv")});
  const SendResult homed = run_sealsend(dir, {"--port", sim.pty(), "home"}, seconds(60));
  AUTOSEAL_SKIP_WITHOUT_HOMING(homed);
  EXPECT_GT(expect_unread_output_changed_nothing(dir, sim, {"-v"}, codes, seconds(90)), 0u);
}

TEST(SealsendSim, JsonAndVerboseOutputNobodyReadsReportsTheDropsInJson) {
  TempDir dir;
  const auto codes = write_codes(dir.file("job.txt"), 2500, 33);
  Sealsim sim(dir, {"--speed", "10", "--seed", "33", "--trace", dir.file("trace.csv")});
  const SendResult homed = run_sealsend(dir, {"--port", sim.pty(), "home"}, seconds(60));
  AUTOSEAL_SKIP_WITHOUT_HOMING(homed);
  EXPECT_GT(expect_unread_output_changed_nothing(dir, sim, {"--json", "-v"}, codes, seconds(90)), 0u);
}

}  // namespace
}  // namespace autoseal::sender::testing
