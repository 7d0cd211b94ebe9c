// sealsim's simulated machine through the real binary: the table's options refused with clear
// messages (exit 2, as its other setup errors), the motion trace's header and its rows every
// 10 ms of simulated time, the power-up position, the plot of the travel, and (needing the core's
// homing) homing and a travel move seen in the motion trace with the valve closed and the nozzle
// up.
#include <sys/wait.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "machine_client.h"
#include "sealsim_process.h"

namespace {

using autoseal::testing::MachineClient;
using autoseal::testing::SealsimProcess;
using namespace std::chrono_literals;
using namespace autoseal;

struct SealsimRun {
  int exit_code;
  std::string output;  // stdout and stderr
};

SealsimRun run_sealsim(const std::string& args) {
  const std::string command = std::string(SEALSIM_PATH) + " " + args + " 2>&1";
  FILE* pipe = popen(command.c_str(), "r");
  SealsimRun run{-1, {}};
  if (pipe == nullptr) return run;
  char buffer[4096];
  size_t n = 0;
  while ((n = fread(buffer, 1, sizeof buffer, pipe)) > 0) run.output.append(buffer, n);
  const int status = pclose(pipe);
  run.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return run;
}

std::string temp_path(const std::string& name) {
  return std::string(::testing::TempDir()) + "/autoseal_machine_" + std::to_string(getpid()) + "_" + name;
}

struct MotionRow {
  double t_s, x_mm, y_mm;
  std::string state;
  int valve, nozzle_down;
};

std::vector<MotionRow> read_motion(const std::string& path, std::string* header) {
  std::ifstream in(path);
  std::getline(in, *header);
  std::vector<MotionRow> rows;
  std::string line;
  while (std::getline(in, line)) {
    std::replace(line.begin(), line.end(), ',', ' ');
    std::istringstream is(line);
    MotionRow r{};
    is >> r.t_s >> r.x_mm >> r.y_mm >> r.state >> r.valve >> r.nozzle_down;
    EXPECT_TRUE(is) << "unreadable row: " << line;
    if (is) rows.push_back(r);
  }
  return rows;
}

// Runs sealsim idle for about `wall` and stops it with SIGTERM; its stdout.
std::string run_idle(const std::vector<std::string>& args, std::chrono::milliseconds wall) {
  SealsimProcess sim(args);
  EXPECT_FALSE(sim.first_line(10s).empty()) << "sealsim printed no pty path";
  usleep(static_cast<useconds_t>(wall.count() * 1000));
  sim.terminate();
  EXPECT_EQ(sim.wait_exit(10s), 0);
  return sim.output();
}

// PNG's IHDR: width and height, big-endian, at bytes 16..23.
bool png_size(const std::string& path, uint32_t* width, uint32_t* height) {
  std::ifstream in(path, std::ios::binary);
  unsigned char b[24] = {};
  if (!in.read(reinterpret_cast<char*>(b), sizeof b)) return false;
  if (b[1] != 'P' || b[2] != 'N' || b[3] != 'G') return false;
  *width = (uint32_t{b[16]} << 24) | (uint32_t{b[17]} << 16) | (uint32_t{b[18]} << 8) | b[19];
  *height = (uint32_t{b[20]} << 24) | (uint32_t{b[21]} << 16) | (uint32_t{b[22]} << 8) | b[23];
  return true;
}

TEST(SealsimMachine, BadPowerUpIsRefusedWithTheRange) {
  SealsimRun r = run_sealsim("--power-up 600,100");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("--power-up 600,100: X 600 mm lies outside the hard stops [-8, 508] mm"),
            std::string::npos)
      << r.output;
  r = run_sealsim("--power-up 100,-9");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("Y -9 mm lies outside the hard stops [-8, 408] mm"), std::string::npos)
      << r.output;
  for (const char* bad : {"abc", "100", "100,", "1e999,3", "10;20"}) {
    r = run_sealsim(std::string("--power-up '") + bad + "'");
    EXPECT_EQ(r.exit_code, 2) << bad << "\n" << r.output;
    EXPECT_NE(r.output.find(std::string("--power-up `") + bad + "`: expected X,Y in mm"),
              std::string::npos)
        << r.output;
  }
  EXPECT_EQ(r.output.find("sealsim stats"), std::string::npos) << "it must not have run";
}

TEST(SealsimMachine, BadSwitchFaultIsRefusedNamingWhatItTakes) {
  const struct {
    const char* arg;
    const char* why;
  } cases[] = {{"X-mid=never", "unknown switch `X-mid`"},
               {"X-min=sticky", "unknown fault `sticky`"},
               {"Y-max", "no `=`"},
               {"Y-min=stuck@-1", "`-1` is not a time >= 0 s"},
               {"Y-min=stuck@soon", "`soon` is not a time >= 0 s"}};
  for (const auto& c : cases) {
    const SealsimRun r = run_sealsim(std::string("--switch-fault ") + c.arg);
    EXPECT_EQ(r.exit_code, 2) << c.arg << "\n" << r.output;
    EXPECT_NE(r.output.find(std::string("--switch-fault `") + c.arg + "`: " + c.why),
              std::string::npos)
        << r.output;
    EXPECT_NE(r.output.find("SWITCH X-min, X-max, Y-min or Y-max; KIND never, stuck, broken or none"),
              std::string::npos)
        << r.output;
  }
}

TEST(SealsimMachine, TravelOfPlantAndControllerMustAgree) {
  const std::string path = temp_path("travel.cfg");
  {
    std::ofstream out(path);
    out << "x.travel_mm = 480\ncontroller.travel_x_mm = 500\n";
  }
  SealsimRun r = run_sealsim("--config " + path);
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find(path + ":1: x.travel_mm = 480 and " + path +
                          ":2: controller.travel_x_mm = 500 differ"),
            std::string::npos)
      << r.output;
  {
    std::ofstream out(path);
    out << "y.travel_mm = 300.5\n";
  }
  r = run_sealsim("--config " + path);
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("y.travel_mm = 300.5 cannot be the controller's travel setting "
                          "controller.travel_y_mm: it takes mm as a whole number 10 .. 2000"),
            std::string::npos)
      << r.output;
  r = run_sealsim("--travel 600,400 --config " + path);
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("give the travel once"), std::string::npos) << r.output;
}

// One travel for both: the plant's follows the controller's setting, and the other way round.
TEST(SealsimMachine, OneTravelSetsBothAndTheStatsShowIt) {
  const std::string path = temp_path("travel_one.cfg");
  {
    std::ofstream out(path);
    out << "y.travel_mm = 450\n";
  }
  const std::string out = run_idle({"--speed", "20", "--config", path}, 200ms);
  EXPECT_NE(out.find("table:               travel 500 x 450 mm (controller), limits on, switches "
                     "reading pressed: none"),
            std::string::npos)
      << out;
  // The default power-up: the middle of that travel.
  EXPECT_NE(out.find("carriage:            X 250.000 mm, Y 225.000 mm"), std::string::npos) << out;
}

TEST(SealsimMachine, MotionTraceHasItsColumnsAndARowEvery10msFromThePowerUpPosition) {
  const std::string motion = temp_path("motion.csv");
  const std::string out = run_idle({"--speed", "20", "--seed", "5", "--power-up", "12.5,340",
                                    "--motion-trace", motion},
                                   500ms);
  std::string header;
  const std::vector<MotionRow> rows = read_motion(motion, &header);
  EXPECT_EQ(header, "t_s,x_mm,y_mm,state,valve,nozzle_down");
  ASSERT_GT(rows.size(), 100u) << "half a second at --speed 20 is some 10 s simulated";
  for (size_t i = 0; i < rows.size(); ++i) {
    EXPECT_NEAR(rows[i].t_s, 0.010 * static_cast<double>(i + 1), 1e-9) << "row " << i;
    EXPECT_NEAR(rows[i].x_mm, 12.5, 0.001) << "row " << i;
    EXPECT_NEAR(rows[i].y_mm, 340.0, 0.001) << "row " << i;
    EXPECT_EQ(rows[i].state, "IDLE") << "row " << i;
    EXPECT_EQ(rows[i].valve, 0);
    EXPECT_EQ(rows[i].nozzle_down, 0);
  }
  EXPECT_NE(out.find("carriage:            X 12.500 mm, Y 340.000 mm (plant, machine mm; powered up "
                     "at table X 12.500, Y 340.000 mm)"),
            std::string::npos)
      << out;
}

TEST(SealsimMachine, SwitchFaultFromPowerUpReadsPressedAndIsReported) {
  const std::string out =
      run_idle({"--speed", "20", "--switch-fault", "X-max=broken", "--switch-fault", "y-min=never"}, 200ms);
  EXPECT_NE(out.find("switches reading pressed: X-max"), std::string::npos) << out;
  EXPECT_NE(out.find("switch faults:       X-max broken from power-up; Y-min never from power-up"),
            std::string::npos)
      << out;
}

TEST(SealsimMachine, TimedSwitchFaultIsInjectedAtItsTime) {
  const std::string out = run_idle({"--speed", "20", "--switch-fault", "Y-max=stuck@0.5"}, 300ms);
  EXPECT_NE(out.find("switch faults:       Y-max stuck at 0.500 s"), std::string::npos) << out;
  EXPECT_NE(out.find("switches reading pressed: Y-max"), std::string::npos) << out;
}

TEST(SealsimMachine, PlotOfAnIdleMachineShowsTheTable) {
  const std::string png = temp_path("table.png");
  const std::string svg = temp_path("table.svg");
  run_idle({"--speed", "20", "--plot", png, "--plot", svg}, 200ms);
  uint32_t w = 0, h = 0;
  ASSERT_TRUE(png_size(png, &w, &h)) << "no PNG at " << png;
  EXPECT_EQ(w, 1000u);
  EXPECT_EQ(h, 800u);
  std::ifstream in(svg);
  std::ostringstream buffer;
  buffer << in.rdbuf();
  const std::string text = buffer.str();
  for (const char* s : {"X-min", "X-max", "Y-min", "Y-max", "travel (soft limits 0 .. travel)",
                        "travel moves, homing, jogs (dashed)", "bead path: executed (carriage)"}) {
    EXPECT_NE(text.find(s), std::string::npos) << s;
  }
}

// Needs the core's homing and MOVE_TO (issue 10's controller part): HOME from a power-up position,
// then a travel move, seen in the motion trace (homing and moving rows, valve closed, nozzle up
// throughout), the stats (homed, machine position) and the plot (the travel dashed).
TEST(SealsimMachineHoming, HomingAndATravelMoveAreInTheMotionTraceWithTheToolOff) {
  const std::string motion = temp_path("homing.csv");
  const std::string png = temp_path("homing.png");
  const std::string link = temp_path("homing.pty");
  SealsimProcess sim({"--speed", "20", "--seed", "9", "--power-up", "120,80", "--motion-trace",
                      motion, "--plot", png, "--link", link});
  ASSERT_FALSE(sim.first_line(10s).empty());
  {
    MachineClient client(link);
    ASSERT_TRUE(client.is_open());
    ASSERT_TRUE(client.connect(5s));
    ASSERT_TRUE(client.home(60s)) << (client.last_nak() ? nak_reason_name(client.last_nak()->reason)
                                                        : "timed out");
    EXPECT_NEAR(client.status()->machine_x_counts / client.counts_per_mm(), 0.0, 0.05);
    EXPECT_NEAR(client.status()->machine_y_counts / client.counts_per_mm(), 0.0, 0.05);
    ASSERT_TRUE(client.move_to(300, 150, 60s));
  }
  sim.terminate();
  ASSERT_EQ(sim.wait_exit(10s), 0);
  EXPECT_NE(sim.output().find("(controller, homed)"), std::string::npos) << sim.output();

  std::string header;
  const std::vector<MotionRow> rows = read_motion(motion, &header);
  std::set<std::string> states;
  double min_x = 1e9, min_y = 1e9;
  for (const MotionRow& r : rows) {
    states.insert(r.state);
    if (r.state == "HOMING" || r.state == "MOVING") {
      EXPECT_EQ(r.valve, 0) << r.state << " at " << r.t_s;
      EXPECT_EQ(r.nozzle_down, 0) << r.state << " at " << r.t_s;
    }
    if (r.state == "HOMING") {
      min_x = std::min(min_x, r.x_mm);
      min_y = std::min(min_y, r.y_mm);
    }
  }
  EXPECT_TRUE(states.count("HOMING")) << "no HOMING rows";
  EXPECT_TRUE(states.count("MOVING")) << "no MOVING rows";
  // Homing went to the min switches (trip at -2 mm) and stayed off the hard stops (-8 mm).
  EXPECT_LT(min_x, -1.0);
  EXPECT_GT(min_x, -8.0);
  EXPECT_LT(min_y, -1.0);
  EXPECT_GT(min_y, -8.0);
  ASSERT_FALSE(rows.empty());
  EXPECT_NEAR(rows.back().x_mm, 300.0, 0.05);
  EXPECT_NEAR(rows.back().y_mm, 150.0, 0.05);
  uint32_t w = 0, h = 0;
  EXPECT_TRUE(png_size(png, &w, &h));
}

}  // namespace

namespace {

// What a HOME on a faulted switch ends in: the stats' fault name, the motion trace after it.
struct FailedHoming {
  std::string stats;
  std::vector<MotionRow> rows;
  std::optional<StatusMsg> status;
};

FailedHoming home_with(const std::string& fault, const std::string& name) {
  const std::string motion = temp_path(name + ".csv");
  const std::string link = temp_path(name + ".pty");
  FailedHoming out;
  SealsimProcess sim({"--speed", "20", "--seed", "11", "--switch-fault", fault, "--motion-trace",
                      motion, "--link", link});
  EXPECT_FALSE(sim.first_line(10s).empty());
  {
    MachineClient client(link);
    EXPECT_TRUE(client.connect(5s));
    const uint8_t seq = client.command(HomeMsg{kHomeX | kHomeY});
    EXPECT_TRUE(client.wait([](const StatusMsg& s) { return s.state == ControllerState::kFault; },
                            120s, seq))
        << "HOME did not end in a fault";
    // A little longer, so the trace shows the carriage after the fault.
    client.wait([](const StatusMsg&) { return false; }, 300ms);
    out.status = client.status();
  }
  sim.terminate();
  EXPECT_EQ(sim.wait_exit(10s), 0);
  out.stats = sim.output();
  std::string header;
  out.rows = read_motion(motion, &header);
  return out;
}

// Motors off after the fault: the carriage does not move in the rows after it.
void expect_still_after_fault(const std::vector<MotionRow>& rows) {
  auto first = std::find_if(rows.begin(), rows.end(), [](const MotionRow& r) { return r.state == "FAULT"; });
  ASSERT_NE(first, rows.end()) << "no FAULT row";
  // The carriage may coast a little in the first 50 ms (motors off, not braked).
  const auto settled = std::min(first + 5, rows.end() - 1);
  for (auto r = settled; r != rows.end(); ++r) {
    EXPECT_NEAR(r->x_mm, settled->x_mm, 0.01) << "at " << r->t_s;
    EXPECT_NEAR(r->y_mm, settled->y_mm, 0.01) << "at " << r->t_s;
  }
}

}  // namespace

// Needs the core's homing. X-min never triggers: Y homes, then X seeks into the hard stop and
// stalls: FAULT(HOMING_FAILED) X not found, motors off, within (travel + margin) / seek + 1 s of the
// X seek's start.
TEST(SealsimMachineHoming, ANeverTriggeringXMinFailsHomingNamingIt) {
  const FailedHoming h = home_with("X-min=never", "never");
  EXPECT_NE(h.stats.find("[homing failed: X-min switch not found within the travel plus the margin]"),
            std::string::npos)
      << h.stats;
  ASSERT_TRUE(h.status.has_value());
  EXPECT_EQ(h.status->fault, FaultCode::kHomingFailed);
  EXPECT_EQ(h.status->fault_detail, static_cast<uint8_t>(HomingFailure::kXNotFound));
  EXPECT_EQ(h.status->flags & kFlagHomed, 0);
  expect_still_after_fault(h.rows);
  double x_seek_start = -1, fault_at = -1;
  for (const MotionRow& r : h.rows) {
    if (x_seek_start < 0 && r.state == "HOMING" && r.x_mm < 250.0 - 0.05) x_seek_start = r.t_s;
    if (fault_at < 0 && r.state == "FAULT") fault_at = r.t_s;
  }
  ASSERT_GE(x_seek_start, 0) << "X never moved";
  EXPECT_LE(fault_at - x_seek_start, (500.0 + 20.0) / 15.0 + 1.0);
  // It went into the X-min hard stop (-8 mm), never beyond.
  double min_x = 1e9;
  for (const MotionRow& r : h.rows) min_x = std::min(min_x, r.x_mm);
  EXPECT_GE(min_x, -8.0 - 0.01);
}

// Needs the core's homing. Y-min stuck pressed: homing starts by moving off it and it never
// releases: FAULT(HOMING_FAILED) Y stuck, motors off.
TEST(SealsimMachineHoming, AStuckYMinFailsHomingNamingIt) {
  const FailedHoming h = home_with("Y-min=stuck", "stuck");
  EXPECT_NE(h.stats.find("[homing failed: Y-min switch did not release]"), std::string::npos) << h.stats;
  ASSERT_TRUE(h.status.has_value());
  EXPECT_EQ(h.status->fault_detail, static_cast<uint8_t>(HomingFailure::kYStuck));
  expect_still_after_fault(h.rows);
}
