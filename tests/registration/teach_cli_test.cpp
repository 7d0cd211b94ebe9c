// `sealcal teach` as the user runs it: the real sealcal on a pty that is its controlling terminal,
// against the real sealsim on another pty. The field mat lies on the simulated table rotated by
// 1.5 degrees and shifted; the test computes where each marker's centre is in machine mm, drives
// the nozzle there with the jog's keys (10, 1 and 0.1 mm steps, reading where the nozzle is from
// the position sealcal prints), and presses Enter at each. The written machine.yml must give the
// angle within 0.1 degree and the shift within 0.5 mm. A marker taught 2 mm off is refused, named,
// and nothing is written; an unhomed machine without --home and a run without a terminal are
// refused before any jogging.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <poll.h>
#include <signal.h>
#include <stdlib.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cmath>
#include <mutex>
#include <optional>
#include <regex>
#include <string>
#include <thread>
#include <vector>

#include "autoseal/registration/field_mat.h"
#include "autoseal/registration/machine_placement.h"
#include "sealsend_harness.h"

#ifndef SEALCAL_PATH
#error "the test target must define SEALCAL_PATH"
#endif

namespace autoseal::sender::testing {
namespace {

const std::string kSealcal = SEALCAL_PATH;

// sealcal with a fresh pty as its controlling terminal (stdin, stdout and stderr); what it draws
// is collected, keys are written to the master.
class TerminalRun {
 public:
  explicit TerminalRun(const std::vector<std::string>& args) {
    master_ = ::posix_openpt(O_RDWR | O_NOCTTY);
    if (master_ < 0 || ::grantpt(master_) != 0 || ::unlockpt(master_) != 0) throw std::runtime_error("no pty");
    const std::string terminal = ::ptsname(master_);
    std::vector<std::string> argv = {kSealcal};
    argv.insert(argv.end(), args.begin(), args.end());
    pid_ = ::fork();
    if (pid_ < 0) throw std::runtime_error("fork failed");
    if (pid_ == 0) {
      ::setsid();  // the pty becomes this session's controlling terminal as it opens
      const int tty = ::open(terminal.c_str(), O_RDWR);
      if (tty < 0) ::_exit(127);
      ::dup2(tty, STDIN_FILENO);
      ::dup2(tty, STDOUT_FILENO);
      ::dup2(tty, STDERR_FILENO);
      std::vector<char*> raw;
      for (const std::string& a : argv) raw.push_back(const_cast<char*>(a.c_str()));
      raw.push_back(nullptr);
      ::execv(raw[0], raw.data());
      ::_exit(127);
    }
    drain_ = std::thread([this] {
      char buffer[1024];
      while (draining_) {
        pollfd p{master_, POLLIN, 0};
        if (::poll(&p, 1, 10) > 0) {
          const ssize_t n = ::read(master_, buffer, sizeof buffer);
          if (n > 0) {
            std::lock_guard<std::mutex> lock(mutex_);
            screen_.append(buffer, static_cast<size_t>(n));
          } else if (n <= 0 && (p.revents & POLLHUP) != 0) {
            std::this_thread::sleep_for(milliseconds(10));
          }
        }
      }
    });
  }
  ~TerminalRun() {
    if (!exit_code_) {
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, nullptr, 0);
    }
    draining_ = false;
    drain_.join();
    ::close(master_);
  }
  void keys(const std::string& typed) {
    ASSERT_EQ(::write(master_, typed.data(), typed.size()), static_cast<ssize_t>(typed.size()));
  }
  std::string screen() {
    std::lock_guard<std::mutex> lock(mutex_);
    return screen_;
  }
  // Waits until the screen contains `text`, at most `limit`.
  bool wait_for_text(const std::string& text, milliseconds limit) {
    const auto deadline = std::chrono::steady_clock::now() + limit;
    while (std::chrono::steady_clock::now() < deadline) {
      if (contains(screen(), text)) return true;
      std::this_thread::sleep_for(milliseconds(10));
    }
    return false;
  }
  std::optional<int> wait(milliseconds limit) {
    const auto deadline = std::chrono::steady_clock::now() + limit;
    while (!exit_code_ && std::chrono::steady_clock::now() < deadline) {
      int status = 0;
      if (::waitpid(pid_, &status, WNOHANG) == pid_) {
        exit_code_ = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
        break;
      }
      std::this_thread::sleep_for(milliseconds(10));
    }
    std::this_thread::sleep_for(milliseconds(100));  // the last output
    return exit_code_;
  }

 private:
  int master_ = -1;
  pid_t pid_ = -1;
  std::optional<int> exit_code_;
  std::atomic<bool> draining_{true};
  std::mutex mutex_;
  std::string screen_;
  std::thread drain_;
};

struct Position {
  double x, y;
};

// The last position sealcal drew with the carriage standing (IDLE).
std::optional<Position> idle_position(const std::string& screen) {
  static const std::regex line(R"(X +(-?[0-9]+\.[0-9]+) mm  Y +(-?[0-9]+\.[0-9]+) mm  IDLE)");
  std::optional<Position> last;
  for (auto it = std::sregex_iterator(screen.begin(), screen.end(), line); it != std::sregex_iterator(); ++it) {
    last = Position{std::stod((*it)[1]), std::stod((*it)[2])};
  }
  return last;
}

// The mat on the simulated table: machine = R(angle) field + shift.
constexpr double kAngleDeg = 1.5;
constexpr double kShiftX = 40.0;
constexpr double kShiftY = 355.0;

Position machine_of_marker(int id) {
  const double a = kAngleDeg * M_PI / 180.0;
  const auto& c = registration::FieldMat::kMarkerCentre[static_cast<size_t>(id)];
  return {std::cos(a) * c[0] - std::sin(a) * c[1] + kShiftX, std::sin(a) * c[0] + std::cos(a) * c[1] + kShiftY};
}

// Drives the nozzle to within 0.05 mm of `target` with the jog's keys, one step at a time: the
// largest of 10, 1, 0.1 mm that does not overshoot by more than half of it, then the arrow toward
// the target, then the wait for the carriage to stand at a new position. Five presses in a row
// that move nothing fail at once (a jog the controller refuses): not 600 presses of 3 s each.
void drive_to(TerminalRun& run, Position target) {
  constexpr int kStuckPresses = 5;
  double step = 1.0;  // the jog starts with 1 mm steps
  int stuck = 0;
  for (int presses = 0; presses < 600 && stuck < kStuckPresses; ++presses) {
    std::optional<Position> at;
    for (int i = 0; i < 500 && !at; ++i) {
      at = idle_position(run.screen());
      if (!at) std::this_thread::sleep_for(milliseconds(10));
    }
    ASSERT_TRUE(at) << "no position drawn\n" << run.screen();
    const double rx = target.x - at->x, ry = target.y - at->y;
    const bool along_x = std::abs(rx) >= 0.05;
    const double rem = along_x ? rx : ry;
    if (!along_x && std::abs(ry) < 0.05) return;
    const double want = std::abs(rem) >= 5.0 ? 10.0 : (std::abs(rem) >= 0.5 ? 1.0 : 0.1);
    if (want != step) {
      run.keys(want == 10.0 ? "3" : (want == 1.0 ? "2" : "1"));
      step = want;
    }
    run.keys(along_x ? (rem > 0 ? "l" : "h") : (rem > 0 ? "k" : "j"));
    // Moved: an idle position another `step` along (a key the jog dropped is pressed again).
    const auto deadline = std::chrono::steady_clock::now() + seconds(3);
    bool moved = false;
    while (!moved && std::chrono::steady_clock::now() < deadline) {
      const auto now_at = idle_position(run.screen());
      moved = now_at && std::abs((along_x ? now_at->x - at->x : now_at->y - at->y)) > step / 2;
      if (!moved) std::this_thread::sleep_for(milliseconds(5));
    }
    stuck = moved ? 0 : stuck + 1;
  }
  FAIL() << "the nozzle did not reach " << target.x << ", " << target.y
         << (stuck >= kStuckPresses ? " (the last presses moved nothing)" : "") << "\n" << run.screen();
}

size_t count_of(const std::string& text, const std::string& what) {
  size_t n = 0;
  for (size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

// Jogs to each marker (its true machine position plus `offset` for one of them) and presses Enter.
void teach_markers(TerminalRun& run, int off_marker = -1, Position offset = {0, 0}) {
  ASSERT_TRUE(run.wait_for_text("marker 0 (field -25, 25 mm) and press Enter", seconds(20))) << run.screen();
  for (int id = 0; id < registration::FieldMat::kMarkerCount; ++id) {
    Position target = machine_of_marker(id);
    if (id == off_marker) target = {target.x + offset.x, target.y + offset.y};
    drive_to(run, target);
    if (::testing::Test::HasFatalFailure()) return;
    const std::string recorded = "marker " + std::to_string(id) + " recorded at";
    for (int attempt = 0; attempt < 20 && !contains(run.screen(), recorded); ++attempt) {
      run.keys("\r");
      run.wait_for_text(recorded, milliseconds(500));
    }
    ASSERT_EQ(count_of(run.screen(), recorded), 1u) << run.screen();
  }
}

bool exists(const std::string& path) { return std::filesystem::exists(path); }

TEST(SealcalTeachSim, TheFitRecoversTheMatsAngleAndShift) {
  TempDir dir("sealcal_teach");
  Sealsim sim(dir, {"--speed", "20", "--seed", "111"});
  const SendResult homed = run_sealsend(dir, {"--port", sim.pty(), "home"}, seconds(120));
  AUTOSEAL_SKIP_WITHOUT_HOMING(homed);
  ASSERT_EQ(homed.code, 0) << homed.err;
  const std::string yml = dir.file("machine.yml");
  TerminalRun run({"teach", "--port", sim.pty(), "-o", yml});
  teach_markers(run);
  ASSERT_FALSE(::testing::Test::HasFatalFailure());
  ASSERT_EQ(run.wait(seconds(20)), 0) << run.screen();
  const std::string screen = run.screen();
  EXPECT_TRUE(contains(screen, "rotation:")) << screen;
  EXPECT_TRUE(contains(screen, "residual:    marker 3")) << screen;
  EXPECT_TRUE(contains(screen, "wrote " + yml)) << screen;
  const registration::MachinePlacement p = registration::read_machine_file(yml);
  EXPECT_NEAR(p.rotation_deg, kAngleDeg, 0.1);
  EXPECT_NEAR(p.field_to_machine(0, 2), kShiftX, 0.5);
  EXPECT_NEAR(p.field_to_machine(1, 2), kShiftY, 0.5);
  EXPECT_LT(p.max_residual_mm, 0.2);  // each taught within 0.05 mm of its centre
  const size_t report = screen.find("marker 3 recorded");
  std::printf("%s\n", screen.substr(report == std::string::npos ? 0 : report).c_str());
  std::printf("taught: rotation %.4f deg, shift %.3f %.3f mm, max residual %.3f mm\n", p.rotation_deg,
              p.field_to_machine(0, 2), p.field_to_machine(1, 2), p.max_residual_mm);
}

TEST(SealcalTeachSim, AMarkerTaught2mmOffIsRefusedNamedAndNothingIsWritten) {
  TempDir dir("sealcal_teach");
  Sealsim sim(dir, {"--speed", "20", "--seed", "112"});
  const std::string yml = dir.file("machine.yml");
  TerminalRun run({"teach", "--port", sim.pty(), "--home", "-o", yml});
  if (run.wait_for_text("does not know HOME", seconds(10))) GTEST_SKIP() << run.screen();
  teach_markers(run, 2, {2.0, 0.0});
  ASSERT_FALSE(::testing::Test::HasFatalFailure());
  ASSERT_EQ(run.wait(seconds(20)), 10) << run.screen();
  const std::string screen = run.screen();
  EXPECT_TRUE(contains(screen, "fit refused: marker 2 is")) << screen;
  EXPECT_TRUE(contains(screen, "nothing written to " + yml)) << screen;
  EXPECT_FALSE(exists(yml));
}

// u forgets a marker recorded at the wrong place; f fits from two; the angle still within 0.1 degree.
TEST(SealcalTeachSim, UndoForgetsTheLastAndFFitsFromTwo) {
  TempDir dir("sealcal_teach");
  Sealsim sim(dir, {"--speed", "20", "--seed", "114"});
  const std::string yml = dir.file("machine.yml");
  TerminalRun run({"teach", "--port", sim.pty(), "--home", "--markers", "3,0,2", "-o", yml});
  if (run.wait_for_text("does not know HOME", seconds(10))) GTEST_SKIP() << run.screen();
  ASSERT_TRUE(run.wait_for_text("marker 3 (field -25, -325 mm) and press Enter", seconds(20))) << run.screen();
  ASSERT_TRUE(idle_position(run.screen()) || run.wait_for_text("IDLE", seconds(5)));
  run.keys("f");  // nothing recorded: f is refused
  ASSERT_TRUE(run.wait_for_text("f fits once two markers are recorded (0 so far)", seconds(5))) << run.screen();
  run.keys("\r");  // at the home position, far from marker 3
  ASSERT_TRUE(run.wait_for_text("marker 3 recorded at", seconds(5))) << run.screen();
  run.keys("u");
  ASSERT_TRUE(run.wait_for_text("marker 3 forgotten", seconds(5))) << run.screen();
  for (const int id : {3, 0}) {
    drive_to(run, machine_of_marker(id));
    ASSERT_FALSE(::testing::Test::HasFatalFailure());
    const std::string recorded = "marker " + std::to_string(id) + " recorded at";
    const size_t before = count_of(run.screen(), recorded);
    for (int attempt = 0; attempt < 20 && count_of(run.screen(), recorded) == before; ++attempt) {
      run.keys("\r");
      run.wait_for_text("(or f to fit now)", milliseconds(500));
    }
  }
  ASSERT_TRUE(run.wait_for_text("(or f to fit now)", seconds(5))) << run.screen();
  run.keys("f");
  ASSERT_EQ(run.wait(seconds(20)), 0) << run.screen();
  const registration::MachinePlacement p = registration::read_machine_file(yml);
  const std::string screen = run.screen();
  EXPECT_TRUE(contains(screen, "residual:    marker 3")) << screen;
  EXPECT_TRUE(contains(screen, "residual:    marker 0")) << screen;
  EXPECT_FALSE(contains(screen, "residual:    marker 2")) << "f fitted before marker 2\n" << screen;
  EXPECT_NEAR(p.rotation_deg, kAngleDeg, 0.1);
  EXPECT_NEAR(p.field_to_machine(0, 2), kShiftX, 0.5);
  EXPECT_NEAR(p.field_to_machine(1, 2), kShiftY, 0.5);
}

TEST(SealcalTeachSim, QLeavesWithoutWriting) {
  TempDir dir("sealcal_teach");
  Sealsim sim(dir, {"--speed", "20", "--seed", "115"});
  const std::string yml = dir.file("machine.yml");
  TerminalRun run({"teach", "--port", sim.pty(), "--home", "-o", yml});
  if (run.wait_for_text("does not know HOME", seconds(10))) GTEST_SKIP() << run.screen();
  ASSERT_TRUE(run.wait_for_text("and press Enter", seconds(20))) << run.screen();
  run.keys("q");
  ASSERT_EQ(run.wait(seconds(20)), 130) << run.screen();
  EXPECT_TRUE(contains(run.screen(), "left with q after 0 of 4 markers")) << run.screen();
  EXPECT_FALSE(exists(yml));
}

// The controller silent mid-teach (sealsim stopped): the link is lost, sealcal says so, writes nothing.
TEST(SealcalTeachSim, ALostLinkEndsTheTeachWithNothingWritten) {
  TempDir dir("sealcal_teach");
  Sealsim sim(dir, {"--speed", "20", "--seed", "116"});
  const std::string yml = dir.file("machine.yml");
  TerminalRun run({"teach", "--port", sim.pty(), "--home", "-o", yml});
  if (run.wait_for_text("does not know HOME", seconds(10))) GTEST_SKIP() << run.screen();
  ASSERT_TRUE(run.wait_for_text("and press Enter", seconds(20))) << run.screen();
  run.keys("\r");
  ASSERT_TRUE(run.wait_for_text("marker 0 recorded at", seconds(5))) << run.screen();
  sim.signal(SIGSTOP);  // no frame any more: lost after the 2 s link timeout
  ASSERT_EQ(run.wait(seconds(20)), 5) << run.screen();
  EXPECT_TRUE(contains(run.screen(), "jogging: ")) << run.screen();
  EXPECT_TRUE(contains(run.screen(), "nothing written to " + yml)) << run.screen();
  EXPECT_FALSE(exists(yml));
}

TEST(SealcalTeachSim, AnUnhomedMachineIsRefusedWithoutHome) {
  TempDir dir("sealcal_teach");
  Sealsim sim(dir, {"--speed", "20", "--seed", "113"});
  const std::string yml = dir.file("machine.yml");
  TerminalRun run({"teach", "--port", sim.pty(), "-o", yml});
  ASSERT_EQ(run.wait(seconds(20)), 5) << run.screen();
  EXPECT_TRUE(contains(run.screen(), "the machine is not homed")) << run.screen();
  EXPECT_TRUE(contains(run.screen(), "--home")) << run.screen();
  EXPECT_FALSE(exists(yml));
}

TEST(SealcalTeachCli, WithoutATerminalItRefusesBeforeOpeningThePort) {
  TempDir dir("sealcal_teach");
  Child child({kSealcal, "teach", "--port", "/dev/null", "-o", dir.file("machine.yml")}, dir.file("out"),
              dir.file("err"));
  EXPECT_EQ(child.wait(seconds(20)), 2);
  EXPECT_TRUE(contains(child.errors(), "teach needs a terminal")) << child.errors();
  EXPECT_FALSE(exists(dir.file("machine.yml")));
}

TEST(SealcalTeachCli, MarkersOptionIsChecked) {
  TempDir dir("sealcal_teach");
  for (const char* bad : {"0", "0,7", "1,1", "a,b"}) {
    Child child({kSealcal, "teach", "--port", "/dev/null", "--markers", bad, "-o", dir.file("machine.yml")},
                dir.file("out"), dir.file("err"));
    EXPECT_EQ(child.wait(seconds(20)), 2) << bad;
    EXPECT_TRUE(contains(child.errors(), "--markers")) << child.errors();
  }
}

}  // namespace
}  // namespace autoseal::sender::testing
