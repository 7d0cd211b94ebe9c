// Integration over a real pseudo-tty: start sealsim, stream a few hundred codes to it through the
// slave device with the real sender library (StreamSession on tests/support's PtyLine), then check
// sealsim's trace: every index executed once, in order. Simulated time runs fast (--speed); every
// wait has a generous wall-clock bound and the child is always killed.
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "autoseal/sender/session.h"
#include "autoseal/sim/reference_paths.h"
#include "autoseal/testing/pty_line.h"
#include "autoseal/testing/recording_observer.h"
#include "machine_client.h"
#include "sealsim_process.h"

namespace {

using Clock = std::chrono::steady_clock;
namespace sender = autoseal::sender;
using sender::testing::PtyLine;
using sender::testing::RecordingObserver;
using autoseal::testing::MachineClient;
using autoseal::testing::SealsimProcess;

struct TraceRow {
  uint32_t index;
  int code;
  int target_x, target_y;
  double x_mm, y_mm, t_s;
  std::string session;
};

std::vector<TraceRow> read_trace(const std::string& path, std::string* header) {
  std::ifstream in(path);
  std::vector<TraceRow> rows;
  std::getline(in, *header);
  std::string line;
  while (std::getline(in, line)) {
    std::replace(line.begin(), line.end(), ',', ' ');
    std::istringstream is(line);
    TraceRow r{};
    is >> r.index >> r.code >> r.target_x >> r.target_y >> r.x_mm >> r.y_mm >> r.t_s >> r.session;
    if (is) rows.push_back(r);
  }
  return rows;
}

std::string temp_path(const std::string& name) {
  return (std::string(::testing::TempDir()) + "/autoseal_" + std::to_string(getpid()) + "_" + name);
}

// sealsim's --speed in these tests. The session's heartbeats come as often in simulated time as
// sealsend's 100 ms do on the real robot, so the controller's link watchdog (500 ms simulated,
// 25 ms of wall time) sees the line as a robot would and the job streams instead of holding.
constexpr int kSpeed = 20;

sender::SessionOptions session_options(uint8_t first_seq) {
  sender::SessionOptions options;
  options.first_seq = first_seq;
  options.timing.heartbeat_interval = std::chrono::milliseconds(100) / kSpeed;
  return options;
}

struct JobResult {
  bool done = false;
  std::string error;
  sender::SessionStats stats;
};

// Where a job runs: its start lattice point (steps from machine zero) and whether the controller
// was homed for it.
struct Placement {
  bool homed = false;
  int32_t start_x = 0;
  int32_t start_y = 0;
};

// Homes the controller and travels to a start that keeps the codes' path 10 mm inside the
// travel (500 x 400 mm), the way sealsend --home --start does. A controller that refuses HOME
// (a core before homing) runs the job where it stands: the Placement says which.
// `first_index` > 0: where that code starts (a resumed job).
Placement place_job(const std::string& path, const std::vector<autoseal::DirectionCode>& codes,
                    uint32_t first_index = 0) {
  const auto points = autoseal::sim::lattice_points(codes);
  int32_t min_x = 0, min_y = 0;
  for (const auto& p : points) {
    min_x = std::min(min_x, p.x);
    min_y = std::min(min_y, p.y);
  }
  MachineClient client(path);
  EXPECT_TRUE(client.is_open());
  EXPECT_TRUE(client.connect(std::chrono::seconds(5))) << "no STATUS";
  Placement placement;
  if (!client.home(std::chrono::seconds(30))) {
    EXPECT_TRUE(client.last_nak().has_value()) << "HOME neither completed nor was refused";
    return placement;
  }
  placement = {true, -min_x + 8 + points[first_index].x, -min_y + 8 + points[first_index].y};
  EXPECT_TRUE(client.move_to(placement.start_x * 1.25, placement.start_y * 1.25, std::chrono::seconds(30)))
      << "MOVE_TO the start";
  return placement;
}

// Runs the codes through the pty at `path` until the session finishes or `timeout` passes.
JobResult run_job(const std::string& path, const std::vector<autoseal::DirectionCode>& codes,
                  std::chrono::milliseconds timeout, Placement at = {}) {
  JobResult result;
  PtyLine line(path);
  if (!line.is_open()) {
    result.error = line.error();
    return result;
  }
  RecordingObserver observer;
  sender::StreamSession session(sender::Job{codes, 0, 1.25, at.start_x, at.start_y},
                                session_options(1), line, observer);
  const bool finished = line.run(session, timeout);
  result.done = finished && session.outcome().code == sender::ExitCode::kDone;
  result.error = !finished ? "timed out" : result.done ? "" : session.outcome().message;
  result.stats = session.stats();
  return result;
}

constexpr auto kStartTimeout = std::chrono::seconds(10);
constexpr auto kJobTimeout = std::chrono::seconds(30);
// The tool speed's CV along a bead, at most (percent): issue 12's bar.
constexpr double kToolSpeedCvPercent = 3;

std::vector<std::string> base_args(const std::string& trace, const std::string& link) {
  return {"--speed", std::to_string(kSpeed), "--seed", "7", "--trace", trace, "--link", link,
          "--exit-after-job"};
}

TEST(SealsimPty, RunsAJobAndTracesEveryIndexOnceInOrder) {
  const std::string trace = temp_path("clean.csv");
  const std::string link = temp_path("clean.pty");
  const std::string plot = temp_path("clean.svg");
  auto args = base_args(trace, link);
  args.insert(args.end(), {"--plot", plot});
  SealsimProcess sim(args);
  const std::string pty = sim.first_line(kStartTimeout);
  ASSERT_FALSE(pty.empty()) << "sealsim printed no pty path";
  char target[256] = {};
  ASSERT_GT(readlink(link.c_str(), target, sizeof target - 1), 0) << "--link missing";
  EXPECT_EQ(pty, target);

  const auto codes = autoseal::sim::closed_contour(320);
  const Placement at = place_job(link, codes);
  const JobResult job = run_job(link, codes, kJobTimeout, at);
  if (!job.done) sim.terminate();
  ASSERT_TRUE(job.done) << job.error << "\n" << (sim.wait_exit(std::chrono::seconds(10)), sim.output());
  ASSERT_EQ(sim.wait_exit(std::chrono::seconds(20)), 0) << sim.output();
  EXPECT_NE(sim.output().find("codes executed:      320"), std::string::npos) << sim.output();
  EXPECT_EQ(access(link.c_str(), F_OK), -1) << "--link not removed on exit";
  EXPECT_EQ(access(plot.c_str(), F_OK), 0) << "no plot written";

  std::string header;
  const auto rows = read_trace(trace, &header);
  EXPECT_EQ(header, "index,code,target_x_steps,target_y_steps,x_mm,y_mm,t_s,session");
  ASSERT_EQ(rows.size(), codes.size());
  // Machine coordinates: targets in steps from machine zero (the start plus the path), the
  // carriage in machine mm. Unhomed (a core before homing) the targets are the path's own and
  // the carriage is where sealsim powered it up, the middle of the travel.
  const auto points = autoseal::sim::lattice_points(codes);
  const double origin_x_mm = at.homed ? at.start_x * 1.25 : 250.0;
  const double origin_y_mm = at.homed ? at.start_y * 1.25 : 200.0;
  for (size_t i = 0; i < rows.size(); ++i) {
    EXPECT_EQ(rows[i].index, i);
    EXPECT_EQ(rows[i].code, autoseal::to_value(codes[i]));
    EXPECT_EQ(rows[i].target_x, at.start_x + points[i + 1].x);
    EXPECT_EQ(rows[i].target_y, at.start_y + points[i + 1].y);
    EXPECT_NEAR(rows[i].x_mm, origin_x_mm + points[i + 1].x * 1.25, 0.6) << "row " << i;
    EXPECT_NEAR(rows[i].y_mm, origin_y_mm + points[i + 1].y * 1.25, 0.6) << "row " << i;
    if (i > 0) {
      EXPECT_GE(rows[i].t_s, rows[i - 1].t_s);
    }
  }
  // A closed path: the carriage ends where it started, within the completion tolerance
  // (24 counts = 0.0625 mm) and, homed, the homing's repeatability (a few um).
  EXPECT_NEAR(rows.back().x_mm, origin_x_mm, 0.0626 + (at.homed ? 0.02 : 0.0));
  EXPECT_NEAR(rows.back().y_mm, origin_y_mm, 0.0626 + (at.homed ? 0.02 : 0.0));
}

TEST(SealsimPty, SurvivesInjectedLinkFaults) {
  const std::string trace = temp_path("faults.csv");
  const std::string link = temp_path("faults.pty");
  auto args = base_args(trace, link);
  // Garbage bursts are per wall-clock second: 10/s at --speed 20 is the 0.5 per simulated second
  // this test was written with.
  args.insert(args.end(), {"--rx-corrupt", "0.002", "--rx-drop", "0.002", "--rx-duplicate", "0.002",
                           "--rx-garbage-rate", "10", "--tx-corrupt", "0.002", "--tx-drop", "0.002",
                           "--tx-duplicate", "0.002", "--tx-garbage-rate", "10"});
  SealsimProcess sim(args);
  ASSERT_FALSE(sim.first_line(kStartTimeout).empty());
  const auto codes = autoseal::sim::closed_contour(320);
  const JobResult job = run_job(link, codes, kJobTimeout, place_job(link, codes));
  if (!job.done) sim.terminate();
  ASSERT_TRUE(job.done) << job.error << "\n" << (sim.wait_exit(std::chrono::seconds(10)), sim.output());
  ASSERT_EQ(sim.wait_exit(std::chrono::seconds(20)), 0) << sim.output();
  // The faults really happened, and were recovered from.
  // (Some ~1000 bytes go to the controller: at 0.002 per byte any one kind may by chance be 0.)
  EXPECT_EQ(sim.output().find("injected to controller: corrupted 0, dropped 0, duplicated 0, bursts 0"),
            std::string::npos)
      << sim.output();
  uint64_t naks = 0;
  for (const uint64_t n : job.stats.naks) naks += n;
  EXPECT_GT(job.stats.code_frames_retransmitted + job.stats.command_retransmits + naks +
                job.stats.invalid_frames,
            0u);

  std::string header;
  const auto rows = read_trace(trace, &header);
  ASSERT_EQ(rows.size(), codes.size());
  for (size_t i = 0; i < rows.size(); ++i) EXPECT_EQ(rows[i].index, i);
}

TEST(SealsimPty, ControllerResetMidJobIsSeenAndTheJobResumes) {
  const std::string trace = temp_path("reset.csv");
  const std::string link = temp_path("reset.pty");
  auto args = base_args(trace, link);
  args.insert(args.end(), {"--reset-at-index", "100"});
  SealsimProcess sim(args);
  ASSERT_FALSE(sim.first_line(kStartTimeout).empty());
  const auto codes = autoseal::sim::closed_contour(240);
  const Placement at = place_job(link, codes);
  // The session stops at the reset with the index the rebooted controller reports; a second
  // session on the same line resumes from there, as `sealsend --resume-from` would.
  PtyLine line(link);
  ASSERT_TRUE(line.is_open()) << line.error();
  RecordingObserver observer;
  sender::StreamSession interrupted(sender::Job{codes, 0, 1.25, at.start_x, at.start_y},
                                    session_options(1), line, observer);
  ASSERT_TRUE(line.run(interrupted, kJobTimeout)) << "timed out";
  const sender::Outcome& at_reset = interrupted.outcome();
  EXPECT_EQ(at_reset.code, sender::ExitCode::kControllerReset) << at_reset.message;
  EXPECT_TRUE(at_reset.new_session_id.has_value()) << "the reset was not seen";
  // The reset lost the homing: home again and travel to where the resumed code starts.
  const Placement resume_at = place_job(link, codes, at_reset.done_index);
  sender::StreamSession resumed(sender::Job{codes, at_reset.done_index, 1.25, resume_at.start_x,
                                            resume_at.start_y},
                                session_options(100),
                                line, observer);
  const bool finished = line.run(resumed, kJobTimeout);
  line.close();
  const bool done = finished && resumed.outcome().code == sender::ExitCode::kDone;
  if (!done) sim.terminate();
  ASSERT_TRUE(done) << (finished ? resumed.outcome().message : "timed out") << "\n"
                    << (sim.wait_exit(std::chrono::seconds(10)), sim.output());
  ASSERT_EQ(sim.wait_exit(std::chrono::seconds(20)), 0) << sim.output();

  std::string header;
  const auto rows = read_trace(trace, &header);
  ASSERT_FALSE(rows.empty());
  // Two sessions; in each, indices run consecutively; the first ends at 99; together they cover
  // every index (the second starts where the rebooted controller said the first stopped).
  std::map<std::string, std::vector<uint32_t>> by_session;
  std::vector<std::string> order;
  for (const auto& r : rows) {
    if (by_session.find(r.session) == by_session.end()) order.push_back(r.session);
    by_session[r.session].push_back(r.index);
  }
  ASSERT_EQ(order.size(), 2u);
  const auto& first = by_session[order[0]];
  const auto& second = by_session[order[1]];
  EXPECT_EQ(first.front(), 0u);
  EXPECT_EQ(first.back(), 99u);
  for (size_t i = 1; i < first.size(); ++i) EXPECT_EQ(first[i], first[i - 1] + 1);
  for (size_t i = 1; i < second.size(); ++i) EXPECT_EQ(second[i], second[i - 1] + 1);
  EXPECT_LE(second.front(), 100u);
  EXPECT_EQ(second.back(), codes.size() - 1);
}

// Garbage bursts are per wall-clock second: at --speed 50 a rate of 20/s gives about 20 bursts in
// one second of wall time (per simulated second it would be about 1000).
TEST(SealsimPty, GarbageBurstRateIsPerWallClockSecond) {
  SealsimProcess sim({"--speed", "50", "--seed", "3", "--tx-garbage-rate", "20", "--rx-garbage-rate", "20"});
  ASSERT_FALSE(sim.first_line(kStartTimeout).empty());
  const auto start = Clock::now();
  usleep(1'000'000);
  sim.terminate();
  ASSERT_EQ(sim.wait_exit(std::chrono::seconds(10)), 0);
  const double wall_s = std::chrono::duration<double>(Clock::now() - start).count();
  for (const char* side : {"injected to host:       ", "injected to controller: "}) {
    const std::string& out = sim.output();
    const size_t line = out.find(side);
    ASSERT_NE(line, std::string::npos) << out;
    const size_t at = out.find("bursts ", line);
    ASSERT_NE(at, std::string::npos) << out;
    const int bursts = std::stoi(out.substr(at + 7));
    EXPECT_GE(bursts, 5) << side << "in " << wall_s << " s wall";
    EXPECT_LE(bursts, static_cast<int>(20 * wall_s * 3 + 10)) << side << "in " << wall_s << " s wall";
  }
}

// One bin of sealsim --bead's CSV.
struct BeadRow {
  double s_mm, per_mm, ratio;
};

std::vector<BeadRow> read_bead(const std::string& path, std::string* header) {
  std::ifstream in(path);
  std::vector<BeadRow> rows;
  std::getline(in, *header);
  std::string line;
  while (std::getline(in, line)) {
    BeadRow r{};
    if (std::sscanf(line.c_str(), "%lf,%lf,%lf", &r.s_mm, &r.per_mm, &r.ratio) == 3) rows.push_back(r);
  }
  return rows;
}

// A closed job on sealsim with the dispenser `dispenser` (config lines): the bead's bins and the
// stats.
std::vector<BeadRow> bead_of_job(const std::string& name, const std::string& dispenser, std::string* stats) {
  const std::string config = temp_path(name + ".conf");
  {
    std::ofstream out(config);
    out << dispenser;
  }
  const std::string bead = temp_path(name + ".csv");
  const std::string plot = temp_path(name + ".png");
  const std::string link = temp_path(name + ".pty");
  auto args = base_args(temp_path(name + "_trace.csv"), link);
  args.insert(args.end(), {"--config", config, "--bead", bead, "--bead-plot", plot});
  SealsimProcess sim(args);
  EXPECT_FALSE(sim.first_line(kStartTimeout).empty());
  const auto codes = autoseal::sim::closed_contour(160);
  const JobResult job = run_job(link, codes, kJobTimeout, place_job(link, codes));
  if (!job.done) sim.terminate();
  EXPECT_TRUE(job.done) << job.error;
  EXPECT_EQ(sim.wait_exit(std::chrono::seconds(20)), 0) << sim.output();
  *stats = sim.output();
  EXPECT_EQ(access(plot.c_str(), F_OK), 0) << "no bead plot";
  std::string header;
  const auto rows = read_bead(bead, &header);
  EXPECT_EQ(header, "s_mm,volume_mm3_per_mm,ratio,x_mm,y_mm");
  return rows;
}

TEST(SealsimPty, TheBeadShowsTheDispensersOpeningDeadTimeAsAGapAtTheStart) {
  std::string prompt_stats, late_stats;
  const auto prompt = bead_of_job("bead_prompt",
                                  "dispenser.open_dead_ms = 0\ndispenser.close_dead_ms = 0\ndispenser.lag_ms = 0\n",
                                  &prompt_stats);
  const auto late = bead_of_job("bead_late", "dispenser.open_dead_ms = 200\n", &late_stats);
  ASSERT_GT(prompt.size(), 100u);
  ASSERT_GT(late.size(), 100u);
  // The same path: 0.5 mm bins along the carriage's path, the same length within a bin or two.
  EXPECT_NEAR(static_cast<double>(prompt.size()), static_cast<double>(late.size()), 2.0);
  EXPECT_NEAR(prompt[10].s_mm, 5.0, 1e-9);
  // A prompt valve lays material from the first millimetre on; 200 ms of dead time leave the
  // stretch the carriage covers meanwhile bare (it is at speed within about 70 ms).
  for (size_t i = 2; i < 6; ++i) {
    EXPECT_GT(prompt[i].ratio, 0.5) << "bin " << i;
    EXPECT_LT(late[i].ratio, 0.01) << "bin " << i;
  }
  // Nominal is the flow over the path's cruise speed, which straight and diagonal codes both run
  // at; a code slowed for a corner gets more. Nearly every bin is near nominal.
  size_t between = 0;
  for (const BeadRow& r : prompt) between += r.ratio > 0.6 && r.ratio < 1.3 ? 1u : 0u;
  EXPECT_GT(between, prompt.size() * 95 / 100);
  for (const std::string* stats : {&prompt_stats, &late_stats}) {
    EXPECT_NE(stats->find("  bead:                "), std::string::npos) << *stats;
    EXPECT_NE(stats->find("  bead closure:        gap "), std::string::npos) << *stats;
  }
  // The late valve's bare start is a gap where the closed path's end meets its start.
  const auto closure_gap = [](const std::string& stats) {
    const size_t at = stats.find("bead closure:        gap ");
    return at == std::string::npos ? -1.0 : std::stod(stats.substr(at + 25));
  };
  EXPECT_GE(closure_gap(late_stats), closure_gap(prompt_stats) + 2.0) << late_stats;
}

TEST(SealsimPty, TheToolKeepsItsSpeedAlongTheBeadOnStraightAndDiagonalSides) {
  // The closed contour's eight sides alternate straight and diagonal codes, 45 degrees apart.
  // With the axes at the same speed on every code the diagonal sides ran sqrt(2) times as fast
  // as the straight ones; with the axes' velocities stepping at each turn the tool surged by a
  // tenth after it.
  std::string stats;
  const auto rows = bead_of_job("tool_speed", "", &stats);
  ASSERT_GT(rows.size(), 100u) << "a bead along the contour";
  const size_t at = stats.find("  tool speed:          CV ");
  ASSERT_NE(at, std::string::npos) << stats;
  const double cv_percent = std::stod(stats.substr(at + 26));
  EXPECT_LT(cv_percent, kToolSpeedCvPercent) << stats;
}

TEST(SealsimPty, CleanExitOnSigterm) {
  const std::string link = temp_path("term.pty");
  SealsimProcess sim({"--speed", "5", "--link", link});
  ASSERT_FALSE(sim.first_line(kStartTimeout).empty());
  sim.terminate();
  EXPECT_EQ(sim.wait_exit(std::chrono::seconds(10)), 0);
  EXPECT_NE(sim.output().find("sealsim stats"), std::string::npos);
  EXPECT_EQ(access(link.c_str(), F_OK), -1);
}

}  // namespace
