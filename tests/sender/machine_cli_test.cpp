// sealsend's machine verbs and the machine side of a job, as the user runs them: bad input (each
// with its message and exit code, most without a controller), and runs against sealsim over a
// real pseudo-tty: home then where (two commands, still homed), goto landing, a job that starts
// where --start says, a path leaving the travel refused before anything moves, --resume-from
// after an abort continuing from code N's position, Ctrl-C during a travel move, a jogging
// sealsend killed with SIGKILL (the carriage at rest within 300 ms), and settings
// that survive a sealsim restart (its --eeprom file). The runs that need the controller core's
// homing skip, saying so, until that part is merged.
#include <gtest/gtest.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "sealsend_harness.h"

namespace autoseal::sender::testing {
namespace {

// A row of sealsim's per-code trace with the positions.
struct TracePoint {
  uint32_t index;
  int target_x_steps;
  int target_y_steps;
  double x_mm;
  double y_mm;
  double t_s;
};

// The rows of a CSV file after its header, each split at its commas.
std::vector<std::vector<std::string>> csv_rows(const std::string& path) {
  std::vector<std::vector<std::string>> rows;
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  while (std::getline(in, line)) {
    std::stringstream s(line);
    std::vector<std::string> cells;
    std::string cell;
    while (std::getline(s, cell, ',')) cells.push_back(cell);
    rows.push_back(std::move(cells));
  }
  return rows;
}

std::vector<TracePoint> read_trace_points(const std::string& path) {
  std::vector<TracePoint> rows;
  for (const auto& cells : csv_rows(path)) {
    if (cells.size() < 8) continue;
    rows.push_back({static_cast<uint32_t>(std::stoul(cells[0])), std::stoi(cells[2]), std::stoi(cells[3]),
                    std::stod(cells[4]), std::stod(cells[5]), std::stod(cells[6])});
  }
  return rows;
}

// The carriage while a job runs, from sealsim's --motion-trace (t_s,x_mm,y_mm,state,...).
struct CarriageSample {
  double t_s;
  double x_mm;
  double y_mm;
};

std::vector<CarriageSample> read_running_samples(const std::string& path) {
  std::vector<CarriageSample> rows;
  for (const auto& cells : csv_rows(path)) {
    if (cells.size() >= 4 && cells[3] == "RUNNING") rows.push_back({std::stod(cells[0]), std::stod(cells[1]), std::stod(cells[2])});
  }
  return rows;
}

// How close the carriage's path (the samples joined by straight lines) comes to (x, y).
double closest_approach_mm(const std::vector<CarriageSample>& path, double x, double y) {
  double best = 1e9;
  for (size_t i = 0; i + 1 < path.size(); ++i) {
    const double ax = path[i].x_mm, ay = path[i].y_mm;
    const double dx = path[i + 1].x_mm - ax, dy = path[i + 1].y_mm - ay;
    const double len2 = dx * dx + dy * dy;
    const double t = len2 > 0 ? std::clamp(((x - ax) * dx + (y - ay) * dy) / len2, 0.0, 1.0) : 0.0;
    best = std::min(best, std::hypot(ax + t * dx - x, ay + t * dy - y));
  }
  return best;
}

nlohmann::json event_of(const std::string& out, const std::string& name) {
  for (const auto& e : json_lines(out)) {
    if (e.is_object() && e.value("event", "") == name) return e;
  }
  return {};
}

// A blended code is done once the carriage has reached its target or a later one (controller
// code_completion.cpp), so the trace's carriage position, taken when a code completes, lies near
// its lattice point. Where the path turns at a job's first code, after the start from rest, the
// servos' smoothed reference rounds the turn and the carriage passes about 0.07 mm short of the
// point (sealsim's contour error; the bound is 0.5 mm): that code is checked within this.
constexpr double kRoundedTurnToleranceMm = 0.1;

// dx, dy of each code value (direction_code.h).
constexpr int kDx[9] = {0, -1, 0, 1, 1, 1, 0, -1, -1};
constexpr int kDy[9] = {0, 1, 1, 1, 0, -1, -1, -1, 0};

// sealsend home on `sim`, skipping the test while the core does not home.
#define HOME_OR_SKIP(dir, sim)                                                              \
  do {                                                                                      \
    const SendResult homed_ = run_sealsend(dir, {"--port", (sim).pty(), "home"}, seconds(120)); \
    AUTOSEAL_SKIP_WITHOUT_HOMING(homed_);                                                   \
    ASSERT_EQ(homed_.code, 0) << homed_.err;                                                \
  } while (0)

// --- bad input ----------------------------------------------------------------------------------

TEST(SealsendMachineCli, HelpListsTheVerbsAndTheNewExitCodeMeanings) {
  TempDir dir;
  const SendResult r = run_sealsend(dir, {"--help"}, seconds(10));
  ASSERT_EQ(r.code, 0);
  for (const char* word : {"home", "where", "goto", "jog", "config", "--start", "--here", "--home",
                           "--park", "start_machine_mm", "not homed", "soft limit", "homing failed",
                           "limit switch", "jog without a terminal", "outside the travel", "after --"}) {
    EXPECT_TRUE(contains(r.out, word)) << "missing from --help: " << word;
  }
}

TEST(SealsendMachineCli, GotoWithMalformedNumbersIsExit2NamingThem) {
  TempDir dir;
  for (const std::vector<std::string>& xy : {std::vector<std::string>{"12", "abc"},
                                             std::vector<std::string>{"1,5", "3"},
                                             std::vector<std::string>{"nan", "3"}}) {
    const SendResult r = run_sealsend(dir, {"--port", "/dev/null", "goto", xy[0], xy[1]}, seconds(10));
    EXPECT_EQ(r.code, 2) << xy[0] << " " << xy[1];
    EXPECT_TRUE(contains(r.err, "expected two numbers X Y in mm")) << r.err;
    EXPECT_TRUE(contains(r.err, "'" + xy[0] + "' '" + xy[1] + "'")) << r.err;
  }
}

TEST(SealsendMachineCli, GotoWithOneNumberIsAUsageError) {
  TempDir dir;
  const SendResult r = run_sealsend(dir, {"--port", "/dev/null", "goto", "12"}, seconds(10));
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(contains(r.err, "Y")) << r.err;
}

TEST(SealsendMachineCli, MalformedStartAndParkAreExit2) {
  TempDir dir;
  write_codes(dir.file("c.txt"), 10, 1);
  for (const char* option : {"--start", "--park"}) {
    for (const char* value : {"12", "1,x", "1;2", "1,2,3"}) {
      const SendResult r = run_sealsend(dir, {"--port", "/dev/null", option, value, dir.file("c.txt")}, seconds(10));
      EXPECT_EQ(r.code, 2) << option << " " << value;
      EXPECT_TRUE(contains(r.err, std::string(option) + ": expected X,Y")) << r.err;
    }
  }
}

TEST(SealsendMachineCli, JogWithoutATerminalIsExit2) {
  TempDir dir;
  // The test's stdin is /dev/null: no terminal. Refused before the port is opened.
  const SendResult r = run_sealsend(dir, {"--port", "/dev/null", "jog"}, seconds(10));
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(contains(r.err, "jog needs a terminal")) << r.err;
  EXPECT_TRUE(contains(r.err, "sealsend goto X Y")) << r.err;
}

TEST(SealsendMachineCli, AFileWithoutAStartNamesTheThreeWays) {
  TempDir dir;
  write_text(dir.file("nostart.txt"), "# format: autoseal-codes 1\n# step_mm: 1.25\n4\n4\n2\n");
  for (const std::vector<std::string>& args :
       {std::vector<std::string>{"--port", "/dev/null", dir.file("nostart.txt")},
        std::vector<std::string>{"--dry-run", dir.file("nostart.txt")}}) {
    const SendResult r = run_sealsend(dir, args, seconds(10));
    EXPECT_EQ(r.code, 2);
    EXPECT_TRUE(contains(r.err, "nostart.txt says nowhere where the job starts")) << r.err;
    for (const char* way : {"start_machine_mm: X Y", "--start X,Y", "--here"}) {
      EXPECT_TRUE(contains(r.err, way)) << r.err;
    }
  }
}

TEST(SealsendMachineCli, StartAndHereTogetherAreAUsageError) {
  TempDir dir;
  write_codes(dir.file("c.txt"), 10, 1);
  const SendResult r = run_sealsend(dir, {"--dry-run", "--here", "--start", "1,2", dir.file("c.txt")}, seconds(10));
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(contains(r.err, "--start and --here")) << r.err;
}

TEST(SealsendMachineCli, AVerbWithACodesFileIsAUsageErrorAndAFileNamedLikeAVerbGoesAfterDashDash) {
  TempDir dir;
  write_codes(dir.file("c.txt"), 10, 1);
  const SendResult mixed = run_sealsend(dir, {"--port", "/dev/null", "home", dir.file("c.txt")}, seconds(10));
  EXPECT_EQ(mixed.code, 2);
  EXPECT_TRUE(contains(mixed.err, "after --")) << mixed.err;
  // A codes file called `home` in the current folder: after --, it is the file.
  write_codes(dir.file("home"), 10, 1);
  const SendResult file = run_sealsend(dir, {"--dry-run", "--", dir.file("home")}, seconds(10));
  EXPECT_EQ(file.code, 0) << file.err;
  EXPECT_TRUE(contains(file.out, "dry run of")) << file.out;
}

TEST(SealsendMachineCli, AnUnknownSettingIsExit2WithItsName) {
  TempDir dir;
  const SendResult r = run_sealsend(dir, {"--port", "/dev/null", "config", "set", "travel_z_mm", "5"}, seconds(10));
  EXPECT_EQ(r.code, 2) << "refused before the port is opened";
  EXPECT_TRUE(contains(r.err, "unknown setting 'travel_z_mm'")) << r.err;
}

TEST(SealsendMachineCli, ASettingOutOfRangeOrMalformedIsExit2WithTheNameAndRange) {
  TempDir dir;
  for (const char* value : {"5000", "9", "4.5", "lots"}) {
    const SendResult r = run_sealsend(dir, {"--port", "/dev/null", "config", "set", "travel_x_mm", value}, seconds(10));
    EXPECT_EQ(r.code, 2) << value;
    EXPECT_TRUE(contains(r.err, "travel_x_mm")) << r.err;
    EXPECT_TRUE(contains(r.err, "10..2000")) << r.err;
  }
}

TEST(SealsendMachineCli, ConfigLoadNamesEveryBadLineAndWritesNothing) {
  TempDir dir;
  write_text(dir.file("machine.cfg"),
             "# the shop's machine\ntravel_x_mm 480\nbogus 3\ntravel_y_mm 99999\nkp_q8\n");
  // /dev/null is no port: exit 2 (not 3) shows the file was refused before any port was opened.
  const SendResult r = run_sealsend(dir, {"--port", "/dev/null", "config", "load", dir.file("machine.cfg")}, seconds(10));
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(contains(r.err, "machine.cfg:3: unknown setting 'bogus'")) << r.err;
  EXPECT_TRUE(contains(r.err, "machine.cfg:4: travel_y_mm = 99999 is out of its range 10..2000")) << r.err;
  EXPECT_TRUE(contains(r.err, "machine.cfg:5: kp_q8 has no value")) << r.err;
  EXPECT_TRUE(contains(r.err, "3 bad lines")) << r.err;
  EXPECT_TRUE(contains(r.err, "nothing was written")) << r.err;
}

TEST(SealsendMachineCli, DryRunShowsTheTravelAndTheStartRoundedToTheLattice) {
  TempDir dir;
  write_text(dir.file("s.txt"),
             "# format: autoseal-codes 1\n# step_mm: 1.25\n# start_machine_mm: 100.3 50\n4\n4\n2\n");
  const SendResult r = run_sealsend(dir, {"--dry-run", dir.file("s.txt")}, seconds(10));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(contains(r.out, "travel:      0..500 x 0..400 mm")) << r.out;
  EXPECT_TRUE(contains(r.out, "start:       (100.000, 50.000) mm")) << r.out;
  EXPECT_TRUE(contains(r.out, "rounded to the 1.25 mm lattice from (100.300, 50.000) mm")) << r.out;
  EXPECT_TRUE(contains(r.out, "inside the travel")) << r.out;
}

TEST(SealsendMachineCli, DryRunRefusesAPathLeavingTheTravelNamingTheIndexAndWhere) {
  TempDir dir;
  write_text(dir.file("s.txt"), "# format: autoseal-codes 1\n# step_mm: 1.25\n4\n4\n4\n4\n");
  const SendResult r = run_sealsend(dir, {"--dry-run", "--start", "497.5,10", dir.file("s.txt")}, seconds(10));
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(contains(r.err, "leaves the travel 0..500 x 0..400 mm")) << r.err;
  EXPECT_TRUE(contains(r.err, "code index 2, which goes to (501.250, 10.000) mm")) << r.err;
}

// --- against sealsim, without homing ---------------------------------------------------------

TEST(SealsendMachineSim, WhereShowsStateHomedPositionSwitchesAndButtons) {
  TempDir dir;
  Sealsim sim(dir, {"--speed", "20", "--seed", "51"});
  const SendResult r = run_sealsend(dir, {"--port", sim.pty(), "--json", "where"}, seconds(20));
  ASSERT_EQ(r.code, 0) << r.err;
  const auto where = event_of(r.out, "where");
  ASSERT_TRUE(where.is_object()) << r.out;
  EXPECT_EQ(where.value("state", ""), "IDLE");
  EXPECT_FALSE(where.value("homed", true)) << "not homed at boot";
  for (const char* key : {"x_mm", "y_mm", "switches", "buttons", "estop", "travel_mm"}) {
    EXPECT_TRUE(where.contains(key)) << key;
  }
  const SendResult text = run_sealsend(dir, {"--port", sim.pty(), "where"}, seconds(20));
  ASSERT_EQ(text.code, 0) << text.err;
  for (const char* word : {"state:     IDLE", "homed:     no", "position:  X", "X-min", "Y-max", "feed hold"}) {
    EXPECT_TRUE(contains(text.out, word)) << text.out;
  }
}

TEST(SealsendMachineSim, AJobOnAnUnhomedControllerIsRefusedSayingHowToHome) {
  TempDir dir;
  write_codes(dir.file("job.txt"), 50, 52);
  Sealsim sim(dir, {"--speed", "20", "--seed", "52", "--trace", dir.file("trace.csv")});
  const SendResult r = run_sealsend(dir, {"--port", sim.pty(), dir.file("job.txt")}, seconds(20));
  sim.stop();
  EXPECT_EQ(r.code, 4) << r.err;
  EXPECT_TRUE(contains(r.err, "not homed")) << r.err;
  EXPECT_TRUE(contains(r.err, "sealsend --port " + sim.pty() + " home")) << r.err;
  EXPECT_TRUE(contains(r.err, "--home")) << r.err;
  EXPECT_TRUE(read_trace(dir.file("trace.csv")).empty());
}

TEST(SealsendMachineSim, APathLeavingTheTravelIsRefusedBeforeAnythingMoves) {
  TempDir dir;
  // From (490, 200) mm eight codes east: code index 7 reaches 500 mm, index 8 leaves.
  std::string text = "# format: autoseal-codes 1\n# step_mm: 1.25\n# start_machine_mm: 490 200\n";
  for (int i = 0; i < 12; ++i) text += "4\n";
  write_text(dir.file("job.txt"), text);
  Sealsim sim(dir, {"--speed", "20", "--seed", "53", "--trace", dir.file("trace.csv")});
  const SendResult r = run_sealsend(dir, {"--port", sim.pty(), "-v", "--home", dir.file("job.txt")}, seconds(20));
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_TRUE(contains(r.err, "leaves the travel 0..500 x 0..400 mm at code index 8")) << r.err;
  EXPECT_TRUE(contains(r.err, "(501.250, 200.000) mm")) << r.err;
  for (const char* moving : {"-> HOME", "-> MOVE_TO", "-> START", "-> JOG"}) {
    EXPECT_FALSE(contains(r.err, moving)) << "sent before the refusal: " << moving;
  }
  sim.stop();
  EXPECT_TRUE(read_trace(dir.file("trace.csv")).empty());
}

TEST(SealsendMachineSim, GotoOutsideTheTravelIsExit2AndNothingMoves) {
  TempDir dir;
  Sealsim sim(dir, {"--speed", "20", "--seed", "54"});
  for (const std::vector<std::string>& xy : {std::vector<std::string>{"600", "10"},
                                             std::vector<std::string>{"-5", "10"},
                                             std::vector<std::string>{"10", "400.5"}}) {
    const SendResult r = run_sealsend(dir, {"--port", sim.pty(), "-v", "goto", xy[0], xy[1]}, seconds(20));
    EXPECT_EQ(r.code, 2) << r.err;
    EXPECT_TRUE(contains(r.err, "outside the travel 0..500 x 0..400 mm")) << r.err;
    EXPECT_FALSE(contains(r.err, "-> MOVE_TO")) << r.err;
  }
}

TEST(SealsendMachineSim, AGeometryMismatchIsRefusedBeforeTheTravelMove) {
  TempDir dir;
  write_codes(dir.file("job.txt"), 30, 55, 1.0);
  Sealsim sim(dir, {"--speed", "20", "--seed", "55"});
  const SendResult r = run_sealsend(dir, {"--port", sim.pty(), "-v", "--home", dir.file("job.txt")}, seconds(20));
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_TRUE(contains(r.err, "step geometry mismatch")) << r.err;
  EXPECT_FALSE(contains(r.err, "-> HOME")) << r.err;
}

// --- against sealsim, with the core's homing -------------------------------------------------

TEST(SealsendMachineSim, HomeThenWhereInTwoCommandsFindsItStillHomed) {
  TempDir dir;
  Sealsim sim(dir, {"--speed", "20", "--seed", "61"});
  const SendResult home = run_sealsend(dir, {"--port", sim.pty(), "--json", "home"}, seconds(120));
  AUTOSEAL_SKIP_WITHOUT_HOMING(home);
  ASSERT_EQ(home.code, 0) << home.err;
  const SendResult where = run_sealsend(dir, {"--port", sim.pty(), "--json", "where"}, seconds(20));
  ASSERT_EQ(where.code, 0) << where.err;
  const auto w = event_of(where.out, "where");
  EXPECT_TRUE(w.value("homed", false)) << where.out;
  EXPECT_EQ(w.value("state", ""), "IDLE");
  EXPECT_NEAR(w.value("x_mm", -1.0), 0.0, 0.05) << "homing ends at machine zero";
  EXPECT_NEAR(w.value("y_mm", -1.0), 0.0, 0.05);
  ASSERT_TRUE(hello_of(home.out) && hello_of(where.out));
  EXPECT_EQ(hello_of(where.out)->session_id, hello_of(home.out)->session_id) << "the second open reset the board";
  EXPECT_TRUE(contains(sim.stop(), "resets on open:      0 of 2 opens"));
}

TEST(SealsendMachineSim, GotoLandsWithinFiveHundredthsOfAMillimetre) {
  TempDir dir;
  Sealsim sim(dir, {"--speed", "20", "--seed", "62"});
  HOME_OR_SKIP(dir, sim);
  const SendResult go = run_sealsend(dir, {"--port", sim.pty(), "goto", "123.4", "56.7"}, seconds(60));
  ASSERT_EQ(go.code, 0) << go.err;
  const SendResult where = run_sealsend(dir, {"--port", sim.pty(), "--json", "where"}, seconds(20));
  const auto w = event_of(where.out, "where");
  EXPECT_NEAR(w.value("x_mm", 0.0), 123.4, 0.05) << where.out;
  EXPECT_NEAR(w.value("y_mm", 0.0), 56.7, 0.05) << where.out;
}

TEST(SealsendMachineSim, AJobWithStartStartsExactlyThere) {
  TempDir dir;
  const auto codes = write_codes(dir.file("job.txt"), 200, 63);
  // The carriage sampled every simulated millisecond (0.02 mm apart at the path speed).
  Sealsim sim(dir, {"--speed", "20", "--seed", "63", "--trace", dir.file("trace.csv"), "--motion-trace",
                    dir.file("motion.csv"), "--motion-period-ms", "1"});
  const SendResult r = run_sealsend(dir, {"--port", sim.pty(), "--home", "--start", "100,50",
                                          "--json", dir.file("job.txt")},
                                    seconds(120));
  AUTOSEAL_SKIP_WITHOUT_HOMING(r);
  ASSERT_EQ(r.code, 0) << r.err;
  sim.stop();
  const auto trace = read_trace_points(dir.file("trace.csv"));
  ASSERT_EQ(trace.size(), codes.size());
  // The first executed point is the start plus the first code's step: its lattice target exactly,
  // and the carriage (the plant's, in sealsim's machine frame) passes within 0.1 mm of it on its
  // way to the second code's point and is that near when the code is done: the servos' smoothed
  // reference rounds the turn there (this path reverses at once, and the carriage turns about
  // 0.07 mm short of the point). The job began with the carriage at the start.
  EXPECT_EQ(trace[0].target_x_steps, 80 + kDx[codes[0]]);
  EXPECT_EQ(trace[0].target_y_steps, 40 + kDy[codes[0]]);
  const auto running = read_running_samples(dir.file("motion.csv"));
  ASSERT_GT(running.size(), 100u);
  EXPECT_NEAR(running.front().x_mm, 100.0, 0.05);
  EXPECT_NEAR(running.front().y_mm, 50.0, 0.05);
  std::vector<CarriageSample> first_two_codes;
  for (const CarriageSample& c : running) {
    if (c.t_s <= trace[1].t_s) first_two_codes.push_back(c);
  }
  EXPECT_LE(closest_approach_mm(first_two_codes, 100.0 + 1.25 * kDx[codes[0]], 50.0 + 1.25 * kDy[codes[0]]),
            kRoundedTurnToleranceMm);
  EXPECT_NEAR(trace[0].x_mm, 100.0 + 1.25 * kDx[codes[0]], kRoundedTurnToleranceMm);
  EXPECT_NEAR(trace[0].y_mm, 50.0 + 1.25 * kDy[codes[0]], kRoundedTurnToleranceMm);
}

TEST(SealsendMachineSim, ResumeFromAfterAnAbortContinuesFromCodeNsPosition) {
  TempDir dir;
  const auto codes = write_codes(dir.file("job.txt"), 3000, 64);
  Sealsim sim(dir, {"--speed", "10", "--seed", "64", "--trace", dir.file("trace.csv")});
  uint32_t done = 0;
  const SendResult first = ctrl_c_mid_job(dir, sim.pty(), 3000, seconds(1), &done);
  AUTOSEAL_SKIP_WITHOUT_HOMING(first);
  ASSERT_EQ(first.code, 130) << first.err;
  // Where code `done` starts, steps from machine zero.
  int x = static_cast<int>(std::lround(kJobStartXmm / 1.25));
  int y = static_cast<int>(std::lround(kJobStartYmm / 1.25));
  for (uint32_t i = 0; i < done; ++i) {
    x += kDx[codes[i]];
    y += kDy[codes[i]];
  }
  // Somewhere else first: the resume must travel back to code N's start by itself.
  ASSERT_EQ(run_sealsend(dir, {"--port", sim.pty(), "goto", "20", "20"}, seconds(60)).code, 0);
  const SendResult second = run_sealsend(
      dir, {"--port", sim.pty(), "--json", "--resume-from", std::to_string(done), dir.file("job.txt")},
      seconds(240));
  ASSERT_EQ(second.code, 0) << second.err;
  sim.stop();
  const auto trace = read_trace_points(dir.file("trace.csv"));
  const auto resumed = std::find_if(trace.begin(), trace.end(), [&](const TracePoint& p) { return p.index == done; });
  ASSERT_NE(resumed, trace.end());
  EXPECT_EQ(resumed->target_x_steps, x + kDx[codes[done]]);
  EXPECT_EQ(resumed->target_y_steps, y + kDy[codes[done]]);
  // The resumed job starts from rest at code N's start, so its first code is a first code.
  EXPECT_NEAR(resumed->x_mm, (x + kDx[codes[done]]) * 1.25, kRoundedTurnToleranceMm);
  EXPECT_NEAR(resumed->y_mm, (y + kDy[codes[done]]) * 1.25, kRoundedTurnToleranceMm);
  expect_each_index_once(read_trace(dir.file("trace.csv")), codes);
}

TEST(SealsendMachineSim, CtrlCDuringATravelMoveStopsItWithTheMotorsOff) {
  TempDir dir;
  Sealsim sim(dir, {"--speed", "2", "--seed", "65"});
  HOME_OR_SKIP(dir, sim);
  const SendResult r = run_sealsend(dir, {"--port", sim.pty(), "--json", "goto", "400", "300"}, seconds(60),
                                    [](Child& child) {
                                      std::this_thread::sleep_for(seconds(2));
                                      child.signal(SIGINT);
                                    });
  EXPECT_EQ(r.code, 130) << r.err;
  const auto result = event_of(r.out, "result");
  EXPECT_TRUE(result.value("motors_off_confirmed", false)) << r.out;
  const SendResult where = run_sealsend(dir, {"--port", sim.pty(), "--json", "where"}, seconds(20));
  const auto w = event_of(where.out, "where");
  EXPECT_EQ(w.value("state", ""), "IDLE");
  EXPECT_LT(w.value("x_mm", 400.0), 399.0) << "stopped on the way";
}

// The jog's dead-man with the sender really killed: `sealsend jog` on a terminal (a pty is its
// controlling terminal), a continuous jog east, then SIGKILL. The carriage is at rest within
// 300 ms of the kill: sealsim's motion trace, at --speed 1 so that its simulated time runs with
// the test's clock. The kill's time in the trace is taken from the arrow key's: the first moving
// row is at most a few ms after the key, so the estimate is that much late, never early.
TEST(SealsendMachineSim, AKilledJoggingSenderLeavesTheCarriageStoppedWithin300ms) {
  using clock = std::chrono::steady_clock;
  TempDir dir;
  Sealsim sim(dir, {"--seed", "67", "--power-up", "100,100", "--motion-trace", dir.file("motion.csv")});
  const int master = ::posix_openpt(O_RDWR | O_NOCTTY);
  ASSERT_GE(master, 0);
  ASSERT_EQ(::grantpt(master), 0);
  ASSERT_EQ(::unlockpt(master), 0);
  const std::string terminal = ::ptsname(master);
  const pid_t sender = ::fork();
  ASSERT_GE(sender, 0);
  if (sender == 0) {
    ::setsid();  // the pty becomes this session's controlling terminal as it opens
    const int tty = ::open(terminal.c_str(), O_RDWR);
    if (tty < 0) ::_exit(127);
    ::dup2(tty, STDIN_FILENO);
    ::dup2(tty, STDOUT_FILENO);
    ::dup2(tty, STDERR_FILENO);
    ::execl(kSealsend.c_str(), kSealsend.c_str(), "--port", sim.pty().c_str(), "jog",
            static_cast<char*>(nullptr));
    ::_exit(127);
  }
  // Drain what sealsend draws on its terminal, so that it never blocks on a full pty.
  std::atomic<bool> draining{true};
  std::string screen;
  std::thread drain([&] {
    char buffer[512];
    while (draining) {
      pollfd p{master, POLLIN, 0};
      if (::poll(&p, 1, 20) > 0) {
        const ssize_t n = ::read(master, buffer, sizeof buffer);
        if (n > 0) screen.append(buffer, static_cast<size_t>(n));
      }
    }
  });
  std::this_thread::sleep_for(seconds(2));  // connected, the jog screen up
  ASSERT_EQ(::write(master, "c", 1), 1);   // continuous
  std::this_thread::sleep_for(milliseconds(300));
  const auto arrow = clock::now();
  ASSERT_EQ(::write(master, "\x1b[C", 3), 3);  // east
  std::this_thread::sleep_for(milliseconds(1500));
  const auto killed = clock::now();
  ::kill(sender, SIGKILL);
  ::waitpid(sender, nullptr, 0);
  std::this_thread::sleep_for(seconds(1));
  draining = false;
  drain.join();
  ::close(master);
  const std::string stats = sim.stop();

  struct Row {
    double t_s, x_mm;
    std::string state;
  };
  std::vector<Row> rows;
  std::ifstream in(dir.file("motion.csv"));
  std::string line;
  std::getline(in, line);  // t_s,x_mm,y_mm,state,valve,nozzle_down
  while (std::getline(in, line)) {
    std::replace(line.begin(), line.end(), ',', ' ');
    std::istringstream cells(line);
    Row r{};
    double y_mm = 0;
    cells >> r.t_s >> r.x_mm >> y_mm >> r.state;
    if (cells) rows.push_back(r);
  }
  ASSERT_GT(rows.size(), 100u) << stats;
  // The jog's first row: the first in JOGGING.
  size_t first = 0;
  while (first < rows.size() && rows[first].state != "JOGGING") ++first;
  ASSERT_LT(first, rows.size()) << "the jog never started\n" << screen << "\n" << stats;
  const double killed_s =
      rows[first].t_s + std::chrono::duration<double>(killed - arrow).count();
  // At rest: the last row whose position differs from the one after it, then IDLE.
  size_t last_moving = first;
  for (size_t i = first; i + 1 < rows.size(); ++i) {
    if (std::abs(rows[i + 1].x_mm - rows[i].x_mm) > 1e-4) last_moving = i + 1;
  }
  // Not homed: the slow jog (jog_unhomed_mm_s, 5 mm/s by default) for 1.5 s.
  ASSERT_GT(rows[last_moving].x_mm, rows[first].x_mm + 5.0) << "it jogged east for a while";
  EXPECT_LE(rows[last_moving].t_s - killed_s, 0.300)
      << "at rest " << (rows[last_moving].t_s - killed_s) * 1000 << " ms after the kill";
  std::printf("at rest %.0f ms after the kill (simulated time)\n", (rows[last_moving].t_s - killed_s) * 1000);
  EXPECT_EQ(rows.back().state, "IDLE") << "the dead-man ended the jog";
}

TEST(SealsendMachineSim, ParkTravelsThereAfterTheJob) {
  TempDir dir;
  write_codes(dir.file("job.txt"), 100, 66);
  Sealsim sim(dir, {"--speed", "20", "--seed", "66"});
  const SendResult r = run_sealsend(dir, {"--port", sim.pty(), "--home", "--park", "10,10", dir.file("job.txt")},
                                    seconds(120));
  AUTOSEAL_SKIP_WITHOUT_HOMING(r);
  ASSERT_EQ(r.code, 0) << r.err;
  const SendResult where = run_sealsend(dir, {"--port", sim.pty(), "--json", "where"}, seconds(20));
  const auto w = event_of(where.out, "where");
  EXPECT_NEAR(w.value("x_mm", 0.0), 10.0, 0.05);
  EXPECT_NEAR(w.value("y_mm", 0.0), 10.0, 0.05);
}

// sealsim with its EEPROM in dir/eeprom (its --eeprom option, another part of issue 10): skipped
// while this sealsim does not have it.
bool start_sealsim_with_eeprom(std::optional<Sealsim>& sim, const TempDir& dir, const std::string& seed) {
  sim.reset();
  try {
    sim.emplace(dir, std::vector<std::string>{"--speed", "20", "--seed", seed, "--eeprom", dir.file("eeprom")});
  } catch (const std::runtime_error&) {
    return false;
  }
  return true;
}

#define SKIP_WITHOUT_SETTINGS(result)                                                     \
  do {                                                                                    \
    if ((result).code == 3 && contains((result).err, "does not know")) {                  \
      GTEST_SKIP() << "the controller core does not implement the settings yet: " << (result).err; \
    }                                                                                     \
  } while (0)

TEST(SealsendMachineSim, ConfigListsEverySettingWithValueRangeAndMeaning) {
  TempDir dir;
  Sealsim sim(dir, {"--speed", "20", "--seed", "67"});
  const SendResult r = run_sealsend(dir, {"--port", sim.pty(), "config"}, seconds(30));
  SKIP_WITHOUT_SETTINGS(r);
  ASSERT_EQ(r.code, 0) << r.err;
  for (const char* line : {"travel_x_mm", "500", "10..2000", "soft limits", "homing_pulloff_um", "counts_per_rev"}) {
    EXPECT_TRUE(contains(r.out, line)) << r.out;
  }
  const SendResult json = run_sealsend(dir, {"--port", sim.pty(), "--json", "config"}, seconds(30));
  const auto settings = event_of(json.out, "settings");
  ASSERT_TRUE(settings["settings"].is_array()) << json.out;
  EXPECT_EQ(settings["settings"][0].value("name", ""), "counts_per_rev");
}

TEST(SealsendMachineSim, ConfigSetAndSaveSurviveASealsimRestart) {
  TempDir dir;
  std::optional<Sealsim> sim;
  if (!start_sealsim_with_eeprom(sim, dir, "68")) GTEST_SKIP() << "this sealsim has no --eeprom yet";
  const SendResult set = run_sealsend(dir, {"--port", sim->pty(), "config", "set", "travel_x_mm", "480"}, seconds(30));
  SKIP_WITHOUT_SETTINGS(set);
  ASSERT_EQ(set.code, 0) << set.err;
  EXPECT_TRUE(contains(set.out, "travel_x_mm = 480, saved")) << set.out;
  const SendResult save = run_sealsend(dir, {"--port", sim->pty(), "config", "save", dir.file("machine.cfg")}, seconds(30));
  ASSERT_EQ(save.code, 0) << save.err;
  std::stringstream saved;
  saved << std::ifstream(dir.file("machine.cfg")).rdbuf();
  EXPECT_TRUE(contains(saved.str(), "travel_x_mm                    480")) << saved.str();
  ASSERT_TRUE(start_sealsim_with_eeprom(sim, dir, "69"));
  const SendResult after = run_sealsend(dir, {"--port", sim->pty(), "--json", "config"}, seconds(30));
  ASSERT_EQ(after.code, 0) << after.err;
  const auto settings = event_of(after.out, "settings");
  EXPECT_EQ(settings.value("origin", ""), "stored in EEPROM") << after.out;
  bool found = false;
  for (const auto& s : settings["settings"]) {
    if (s.value("name", "") == "travel_x_mm") {
      found = true;
      EXPECT_EQ(s.value("value", 0), 480);
    }
  }
  EXPECT_TRUE(found) << after.out;
  // And a file loaded back sets and saves every line.
  write_text(dir.file("other.cfg"), "travel_x_mm 450\ntravel_y_mm 350\n");
  const SendResult load = run_sealsend(dir, {"--port", sim->pty(), "config", "load", dir.file("other.cfg")}, seconds(30));
  ASSERT_EQ(load.code, 0) << load.err;
  const SendResult where = run_sealsend(dir, {"--port", sim->pty(), "--json", "where"}, seconds(20));
  const auto travel = event_of(where.out, "where")["travel_mm"];
  ASSERT_TRUE(travel.is_array()) << where.out;
  EXPECT_EQ(travel[0], 450) << "HELLO's travel after the load";
  EXPECT_EQ(travel[1], 350);
}

}  // namespace
}  // namespace autoseal::sender::testing
