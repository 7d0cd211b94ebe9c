// What the sealsend tests against a live sealsim share (tests/sender and tests/hil): a temporary
// folder, codes files, the trace and --json readers (the controller's HELLO among them), the
// port's HUPCL read and set as another program would, sealsim in the background on its pty, and a
// sealsend run with a bound on its time. The test target defines SEALSEND_PATH and SEALSIM_PATH.
#pragma once

#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <stdlib.h>
#include <termios.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "process.h"

#if !defined(SEALSEND_PATH) || !defined(SEALSIM_PATH)
#error "the test target must define SEALSEND_PATH and SEALSIM_PATH"
#endif

namespace autoseal::sender::testing {

namespace fs = std::filesystem;
using std::chrono::milliseconds;
using std::chrono::seconds;

inline const std::string kSealsend = SEALSEND_PATH;
inline const std::string kSealsim = SEALSIM_PATH;

class TempDir {
 public:
  explicit TempDir(const std::string& prefix = "sealsend_test") {
    std::string pattern = (fs::temp_directory_path() / (prefix + "_XXXXXX")).string();
    path_ = ::mkdtemp(pattern.data());
  }
  // A failed test keeps its folder (the codes, sealsim's trace and output, sealsend's events).
  ~TempDir() {
    if (::testing::Test::HasFailure()) {
      std::fprintf(stderr, "test files kept in %s\n", path_.c_str());
      return;
    }
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  std::string file(const std::string& name) const { return (path_ / name).string(); }

 private:
  fs::path path_;
};

inline void write_text(const std::string& path, const std::string& text) {
  std::ofstream(path) << text;
}

// Where write_codes' jobs start (the header's start_machine_mm), in the middle of the default
// 500 x 400 mm travel, and how far their path may wander from it (in steps, each way).
constexpr double kJobStartXmm = 250.0;
constexpr double kJobStartYmm = 200.0;
constexpr int kJobReachXSteps = 150;
constexpr int kJobReachYSteps = 120;

// A CODES.txt of n codes (all nine values), with a header that says where it starts
// (start_machine_mm). The path stays within kJobReach*Steps of its start, so it lies inside the
// travel: a code that would leave that box is replaced by its opposite.
inline std::vector<int> write_codes(const std::string& path, size_t n, uint64_t seed, double step_mm = 1.25) {
  std::mt19937_64 random(seed);
  std::vector<int> codes;
  std::ostringstream text;
  text << "# format: autoseal-codes 1\n# source: sealsend tests\n# step_mm: " << step_mm
       << "\n# start_machine_mm: " << kJobStartXmm << " " << kJobStartYmm << "\n# count: " << n << "\n";
  // dx, dy of codes 0..8 (direction_code.h): stop, NW, N, NE, E, SE, S, SW, W.
  static constexpr int kDx[9] = {0, -1, 0, 1, 1, 1, 0, -1, -1};
  static constexpr int kDy[9] = {0, 1, 1, 1, 0, -1, -1, -1, 0};
  static constexpr int kOpposite[9] = {0, 5, 6, 7, 8, 1, 2, 3, 4};
  int x = 0, y = 0;
  for (size_t i = 0; i < n; ++i) {
    int code = static_cast<int>(random() % 9);
    if (std::abs(x + kDx[code]) > kJobReachXSteps || std::abs(y + kDy[code]) > kJobReachYSteps) {
      code = kOpposite[code];
    }
    x += kDx[code];
    y += kDy[code];
    codes.push_back(code);
    text << codes.back() << "\n";
  }
  write_text(path, text.str());
  return codes;
}

inline bool contains(const std::string& text, const std::string& what) {
  return text.find(what) != std::string::npos;
}

// Until the controller core implements HOME (issue 10's core part, merged separately), sealsend
// says so and exits 3; a test that needs homing is then skipped, naming why.
#define AUTOSEAL_SKIP_WITHOUT_HOMING(result)                                                   \
  do {                                                                                         \
    if ((result).code == 3 && ::autoseal::sender::testing::contains((result).err, "does not know HOME")) { \
      GTEST_SKIP() << "the controller core does not implement HOME yet: " << (result).err;    \
    }                                                                                          \
  } while (0)

struct TraceRow {
  uint32_t index;
  int code;
  std::string session;
};

inline std::vector<TraceRow> read_trace(const std::string& path) {
  std::vector<TraceRow> rows;
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);  // header
  while (std::getline(in, line)) {
    std::stringstream s(line);
    std::vector<std::string> cells;
    std::string cell;
    while (std::getline(s, cell, ',')) cells.push_back(cell);
    if (cells.size() < 8) continue;
    rows.push_back({static_cast<uint32_t>(std::stoul(cells[0])), std::stoi(cells[1]), cells[7]});
  }
  return rows;
}

inline std::vector<nlohmann::json> json_lines(const std::string& text) {
  std::vector<nlohmann::json> events;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    if (!line.empty() && line[0] == '{') events.push_back(nlohmann::json::parse(line, nullptr, false));
  }
  return events;
}

inline nlohmann::json summary_of(const std::string& text) {
  for (const auto& e : json_lines(text)) {
    if (e.is_object() && e.value("event", "") == "summary") return e;
  }
  return {};
}

// HUPCL in the port's termios, read as any program would: open, tcgetattr, close.
inline std::optional<bool> hupcl_on(const std::string& port) {
  const int fd = ::open(port.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK);
  if (fd < 0) return std::nullopt;
  termios t{};
  const bool ok = ::tcgetattr(fd, &t) == 0;
  ::close(fd);
  if (!ok) return std::nullopt;
  return (t.c_cflag & HUPCL) != 0;
}

// A program that opens the port and closes it with HUPCL set (a terminal's default, as `stty
// hupcl` sets it): closing drops DTR.
inline bool open_and_close_with_hupcl(const std::string& port) {
  const int fd = ::open(port.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK);
  if (fd < 0) return false;
  termios t{};
  bool ok = ::tcgetattr(fd, &t) == 0;
  t.c_cflag |= HUPCL;
  ok = ok && ::tcsetattr(fd, TCSANOW, &t) == 0;
  ::close(fd);
  return ok;
}

struct Hello {
  uint32_t session_id = 0;
  std::string reset_cause;
};

// The controller's HELLO as sealsend's --json reports it (the first, at connect).
inline std::optional<Hello> hello_of(const std::string& out) {
  for (const auto& e : json_lines(out)) {
    if (e.is_object() && e.value("event", "") == "hello") {
      return Hello{e.value("session_id", 0u), e.value("reset_cause", "")};
    }
  }
  return std::nullopt;
}

// sealsim in the background on its pty; stopped (SIGTERM, so it writes its trace) at the end.
class Sealsim {
 public:
  // `prefix` goes before `args` (e.g. --firmware IMAGE for the hardware-in-the-loop tests).
  Sealsim(const TempDir& dir, std::vector<std::string> args, std::vector<std::string> prefix = {})
      : out_(dir.file("sealsim.out")) {
    std::vector<std::string> argv = {kSealsim};
    argv.insert(argv.end(), prefix.begin(), prefix.end());
    argv.insert(argv.end(), args.begin(), args.end());
    // Each test's settings are its own: no EEPROM file shared between tests unless one is named.
    if (std::find(argv.begin(), argv.end(), "--eeprom") == argv.end()) {
      argv.insert(argv.end(), {"--eeprom", "none"});
    }
    // An earlier sealsim's output would pass for this one's until the child truncates it.
    std::remove(out_.c_str());
    child_.emplace(argv, out_, dir.file("sealsim.err"));
    const auto deadline = std::chrono::steady_clock::now() + seconds(10);
    while (std::chrono::steady_clock::now() < deadline) {
      const std::string text = Child::read_file(out_);
      const auto nl = text.find('\n');
      if (nl != std::string::npos) {
        pty_ = text.substr(0, nl);
        return;
      }
      if (!child_->running()) break;
      std::this_thread::sleep_for(milliseconds(10));
    }
    throw std::runtime_error("sealsim did not print its pty: " + Child::read_file(dir.file("sealsim.err")));
  }
  ~Sealsim() { stop(); }
  const std::string& pty() const { return pty_; }
  void signal(int sig) { child_->signal(sig); }
  std::optional<int> wait(std::chrono::milliseconds timeout) { return child_->wait(timeout); }
  // Stops sealsim and returns its stdout (the stats).
  std::string stop() {
    if (child_ && child_->running()) {
      child_->signal(SIGCONT);
      child_->signal(SIGTERM);
      child_->wait(seconds(10));
    }
    return Child::read_file(out_);
  }

 private:
  std::string out_;
  std::optional<Child> child_;
  std::string pty_;
};

struct SendResult {
  std::optional<int> code;
  std::string out;
  std::string err;
  double seconds = 0;
};

inline SendResult run_sealsend(const TempDir& dir, std::vector<std::string> args, std::chrono::milliseconds timeout,
                 const std::function<void(Child&)>& during = {}) {
  std::vector<std::string> argv = {kSealsend};
  argv.insert(argv.end(), args.begin(), args.end());
  static int counter = 0;
  const std::string tag = std::to_string(counter++);
  const auto start = std::chrono::steady_clock::now();
  Child child(argv, dir.file("sealsend" + tag + ".out"), dir.file("sealsend" + tag + ".err"));
  if (during) during(child);
  SendResult r;
  r.code = child.wait(timeout);
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  r.out = child.output();
  r.err = child.errors();
  return r;
}

// Every index of the file in the trace exactly once, each with the file's code (across sessions:
// a reset and a --resume-from may split the job).
inline void expect_each_index_once(const std::vector<TraceRow>& trace, const std::vector<int>& codes) {
  std::map<uint32_t, int> seen;
  for (const TraceRow& row : trace) {
    ++seen[row.index];
    ASSERT_LT(row.index, codes.size());
    EXPECT_EQ(row.code, codes[row.index]) << "index " << row.index;
  }
  ASSERT_EQ(seen.size(), codes.size());
  for (const auto& [index, times] : seen) EXPECT_EQ(times, 1) << "index " << index;
}

// Waits (up to `limit`, and while `child` runs) until sealsim's trace holds at least `rows` codes;
// false if it never did.
inline bool wait_for_trace(const std::string& path, size_t rows, std::chrono::milliseconds limit,
                           Child* child = nullptr) {
  const auto deadline = std::chrono::steady_clock::now() + limit;
  while (std::chrono::steady_clock::now() < deadline) {
    if (read_trace(path).size() >= rows) return true;
    if (child != nullptr && !child->running()) return false;
    std::this_thread::sleep_for(milliseconds(20));
  }
  return false;
}

// sealsend on `pty` streaming the `codes`-code job in dir/job.txt (homing first when needed),
// Ctrl-C (SIGINT) `after` the job's first code ran (dir/trace.csv): exit 130 with the motors
// confirmed off part way through. Returns the run and, in *done, the index below which codes were
// executed.
inline SendResult ctrl_c_mid_job(const TempDir& dir, const std::string& pty, uint32_t codes,
                                 std::chrono::milliseconds after, uint32_t* done) {
  *done = 0;
  const std::string trace = dir.file("trace.csv");
  // Generous wall-clock limits: they catch a hung sender, and the image in simavr under ASan
  // (the sanitizer preset) homes and travels several times slower than real time.
  SendResult r = run_sealsend(dir, {"--port", pty, "--json", "--home", dir.file("job.txt")}, seconds(240),
                              [after, trace](Child& child) {
                                if (!wait_for_trace(trace, 1, seconds(180), &child)) return;
                                std::this_thread::sleep_for(after);
                                child.signal(SIGINT);
                              });
  if (r.code == 3 && contains(r.err, "does not know HOME")) return r;  // AUTOSEAL_SKIP_WITHOUT_HOMING
  EXPECT_EQ(r.code, 130) << r.err;
  const auto summary = summary_of(r.out);
  EXPECT_TRUE(summary.value("motors_off_confirmed", false)) << r.out;
  *done = summary.value("done_index", 0u);
  EXPECT_GT(*done, 0u);
  EXPECT_LT(*done, codes);
  return r;
}

// sealsend with stdout and stderr each into a one-page pipe that nobody reads while the job runs
// (issue 9: a paused pager, a terminal after Ctrl-S): what the robot does may not depend on it.
struct UnreadOutputRun {
  bool job_done_unread = false;     // sealsim's trace showed every code before anyone read
  bool waited_for_reader = false;   // sealsend was still running then: its output did not fit
  std::optional<int> code;
  std::string out;
  std::string err;
  std::string stats;  // sealsim's, after the run
};

// Streams dir/job.txt (`codes` codes) to `sim` with `args` added, waits up to `job_limit` for
// sealsim's trace (dir/trace.csv) to hold every code with no one reading, then reads both pipes
// to the end and stops sealsim.
inline UnreadOutputRun run_with_unread_output(const TempDir& dir, Sealsim& sim,
                                              std::vector<std::string> args, size_t codes,
                                              std::chrono::milliseconds job_limit) {
  std::vector<std::string> argv = {kSealsend, "--port", sim.pty(), "--home"};
  argv.insert(argv.end(), args.begin(), args.end());
  argv.push_back(dir.file("job.txt"));
  UnreadOutputRun r;
  UnreadPipesChild child(argv, 4096);
  const auto deadline = std::chrono::steady_clock::now() + job_limit;
  while (std::chrono::steady_clock::now() < deadline) {
    if (read_trace(dir.file("trace.csv")).size() >= codes) {
      r.job_done_unread = true;
      break;
    }
    std::this_thread::sleep_for(milliseconds(100));
  }
  // A moment for the controller's last replies, still unread.
  std::this_thread::sleep_for(milliseconds(500));
  r.waited_for_reader = child.running();
  r.code = child.read_to_end(seconds(60));
  r.out = child.out();
  r.err = child.err();
  r.stats = sim.stop();
  return r;
}

// The counts N of every "N lines of output dropped" in `text`, in order.
inline std::vector<uint64_t> dropped_line_counts(const std::string& text) {
  std::vector<uint64_t> counts;
  const std::string what = " lines of output dropped: the terminal or pipe was not read";
  for (size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) {
    size_t begin = at;
    while (begin > 0 && std::isdigit(static_cast<unsigned char>(text[begin - 1]))) --begin;
    if (begin < at) counts.push_back(std::stoull(text.substr(begin, at - begin)));
  }
  return counts;
}

// Runs run_with_unread_output and checks what must hold: the whole job ran while nobody read,
// with no stop by the controller's link watchdog, and sealsend delivered its summary and exit code
// once read, with the count of dropped lines (the notes at the gaps adding up to it). Returns the
// count.
inline uint64_t expect_unread_output_changed_nothing(const TempDir& dir, Sealsim& sim,
                                                     std::vector<std::string> args,
                                                     const std::vector<int>& codes,
                                                     std::chrono::milliseconds job_limit) {
  const bool json = std::find(args.begin(), args.end(), "--json") != args.end();
  const UnreadOutputRun r = run_with_unread_output(dir, sim, std::move(args), codes.size(), job_limit);
  EXPECT_TRUE(r.job_done_unread) << "the job did not complete while the output was not read\n"
                                 << r.stats;
  EXPECT_TRUE(r.waited_for_reader) << "sealsend's output fitted in the pipe: the test proves nothing";
  EXPECT_EQ(r.code, 0) << r.err.substr(0, 2000) << "\n" << r.stats;
  EXPECT_TRUE(contains(r.stats, "holds:               0 by the link watchdog")) << r.stats;
  EXPECT_TRUE(contains(r.stats, "faults:              0")) << r.stats;
  const auto trace = read_trace(dir.file("trace.csv"));
  EXPECT_EQ(trace.size(), codes.size()) << r.stats;
  expect_each_index_once(trace, codes);

  uint64_t dropped = 0, noted = 0;
  if (json) {
    const auto summary = summary_of(r.out);
    EXPECT_EQ(summary.value("done_index", 0u), codes.size()) << r.out;
    EXPECT_TRUE(summary.contains("output_lines_dropped")) << r.out;
    dropped = summary.value("output_lines_dropped", uint64_t{0});
    for (const auto& e : json_lines(r.out)) {
      if (e.is_object() && e.value("event", "") == "output_dropped") noted += e.value("lines", uint64_t{0});
    }
  } else {
    const size_t summary_at = r.out.find("sealsend summary");
    EXPECT_NE(summary_at, std::string::npos) << r.out;
    if (summary_at == std::string::npos) return 0;
    EXPECT_TRUE(contains(r.out, "sealsend: job done")) << r.out;
    // The text summary names the dropped lines when there were some.
    const auto in_summary = dropped_line_counts(r.out.substr(summary_at));
    EXPECT_LE(in_summary.size(), 1u) << r.out.substr(summary_at);
    if (!in_summary.empty()) dropped = in_summary[0];
    for (uint64_t n : dropped_line_counts(r.out.substr(0, summary_at))) noted += n;
  }
  EXPECT_EQ(noted, dropped) << "the notes at the gaps add up to the summary's count\n" << r.out;
  std::printf("%llu lines of output dropped while nobody read (%zu B stdout, %zu B stderr)\n",
              static_cast<unsigned long long>(dropped), r.out.size(), r.err.size());
  return dropped;
}

}  // namespace autoseal::sender::testing
