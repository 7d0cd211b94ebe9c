// bench_sender: bytes on the wire per code for a 10,000-code job at 115200 baud, both directions,
// all framing, ACKs, heartbeats and retransmits included, and the controller's queue underruns
// after the first fill. Two runs: the session against the firmware core in simulated real time
// (speed 1, deterministic), and sealsend against sealsim over a real pty at --speed (argv[1],
// default 50). Prints figures; not a timed test.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>
#include <string>

#include "../sender/process.h"
#include "autoseal/messages.h"
#include "autoseal/testing/recording_observer.h"
#include "autoseal/testing/simulated_line.h"

using namespace autoseal;
using namespace autoseal::sender;

namespace {

constexpr size_t kCodes = 10000;

void print_in_process() {
  testing::SimHarness sim(1, 115200);
  const auto codes = testing::make_codes(kCodes, 1);
  testing::RecordingObserver obs;
  // Homed and at the job's start first, as sealsend does (the machine session, not measured).
  const Job job = testing::job_of(codes, 0, 1.25);
  const testing::Prepared prepared = testing::prepare_job(sim, job, 1);
  if (prepared.outcome.code != ExitCode::kDone) {
    std::printf("in-process: preparing the job failed: %s\n", prepared.outcome.message.c_str());
    return;
  }
  const double prepared_s = sim.machine().time_s();
  StreamSession s(job, prepared.options, sim, obs);
  sim.run(s, 3'600'000);
  const SessionStats& st = s.stats();
  const double seconds = sim.machine().time_s() - prepared_s;
  std::printf("in-process, firmware core on SimMachine, 115200 baud, real time (speed 1):\n");
  std::printf("  result %s in %.1f s simulated (%.1f codes/s)\n", exit_code_name(s.outcome().code),
              seconds, static_cast<double>(kCodes) / seconds);
  std::printf("  host->controller %llu B, controller->host %llu B: %.3f B per code\n",
              static_cast<unsigned long long>(st.tx_bytes), static_cast<unsigned long long>(st.rx_bytes),
              static_cast<double>(st.tx_bytes + st.rx_bytes) / kCodes);
  // The keepalive: HEARTBEATs (sent when the line has been idle for 100 ms, and as credit
  // polls) and the ACK that answers each. Wire sizes from the encoder, leading 0x00 included.
  uint8_t wire[kMaxWireFrameSize];
  const double hb_size = static_cast<double>(encode_message(HeartbeatMsg{}, 0, wire, sizeof wire) + 1);
  const double ack_size = static_cast<double>(
      encode_message(AckMsg{1, 0, ControllerState::kRunning, 0, 0, 0}, 0, wire, sizeof wire) + 1);
  const uint64_t hb_frames = st.heartbeats;
  const double keepalive =
      static_cast<double>(st.tx_heartbeat_bytes) + static_cast<double>(hb_frames) * ack_size;
  const double stream = static_cast<double>(st.tx_bytes + st.rx_bytes) - keepalive;
  const double codes_per_s = static_cast<double>(kCodes) / seconds;
  std::printf("  of which the keepalive, heartbeats and their ACKs: %llu x (%.0f + %.0f) B = %.3f B "
              "per code;\n  the job itself (CODES, commands and their answers): %.3f B per code\n",
              static_cast<unsigned long long>(hb_frames), hb_size, ack_size, keepalive / kCodes,
              stream / kCodes);
  // Whatever the sender does, the controller's 500 ms link watchdog needs at least two frames a
  // second, the smallest a HEARTBEAT, even unanswered: time-bound, not code-bound.
  std::printf("  floor of any keepalive for a 500 ms watchdog at %.1f codes/s: 2 x %.0f B/s = %.2f B "
              "per code\n",
              codes_per_s, hb_size, 2.0 * hb_size / codes_per_s);
  // Frame counts by type; the stats index both directions by the type's low nibble.
  const auto print_frames = [](const char* what, const auto& by_type, uint8_t direction_bit) {
    std::printf("  %s:", what);
    for (uint8_t t = 1; t < 16; ++t) {
      if (by_type[t] == 0) continue;
      std::printf(" %s %llu", message_type_name(static_cast<uint8_t>(direction_bit | t)),
                  static_cast<unsigned long long>(by_type[t]));
    }
    std::printf("\n");
  };
  print_frames("frames sent", st.tx_by_type, 0x00);
  print_frames("frames received", st.rx_by_type, 0x80);
  std::printf("  retransmitted codes %llu, underruns after first fill %u\n",
              static_cast<unsigned long long>(st.codes_retransmitted),
              s.last_status() ? s.last_status()->underruns : 9999u);
}

void print_over_pty(double speed) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("bench_sender_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  {
    std::ofstream f(dir / "job.txt");
    // The job starts mid-travel and stays inside it (a code that would wander more than 150
    // steps from the start goes the opposite way), as sealsend requires of a path.
    f << "# format: autoseal-codes 1\n# step_mm: 1.25\n# start_machine_mm: 250 200\n";
    static constexpr uint8_t kOpposite[9] = {0, 5, 6, 7, 8, 1, 2, 3, 4};
    int x = 0, y = 0;
    for (DirectionCode c : testing::make_codes(kCodes, 2)) {
      uint8_t v = to_value(c);
      const StepDelta d = delta_of(c);
      if (std::abs(x + d.dx) > 150 || std::abs(y + d.dy) > 120) v = kOpposite[v];
      x += delta_of(direction_code_from_value(v)).dx;
      y += delta_of(direction_code_from_value(v)).dy;
      f << int(v) << "\n";
    }
  }
  const std::string speed_text = std::to_string(speed);
  testing::Child sim({SEALSIM_PATH, "--baud", "115200", "--speed", speed_text, "--seed", "3"},
                     (dir / "sim.out").string(), (dir / "sim.err").string());
  std::string pty;
  for (int i = 0; i < 500 && pty.empty(); ++i) {
    const std::string text = testing::Child::read_file((dir / "sim.out").string());
    if (text.find('\n') != std::string::npos) pty = text.substr(0, text.find('\n'));
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  // --no-job-log: a benchmark's job is no part's, and the user's own job log is no place for it.
  testing::Child send({SEALSEND_PATH, "--port", pty, "--json", "--home", "--no-job-log", (dir / "job.txt").string()},
                      (dir / "send.out").string(), (dir / "send.err").string());
  const auto rc = send.wait(std::chrono::minutes(20));
  sim.signal(SIGTERM);
  sim.wait(std::chrono::seconds(10));
  nlohmann::json summary;
  std::istringstream lines(send.output());
  std::string line;
  while (std::getline(lines, line)) {
    auto j = nlohmann::json::parse(line, nullptr, false);
    if (j.is_object() && j.value("event", "") == "summary") summary = j;
  }
  std::printf("sealsend against sealsim over a pty, 115200 baud emulated, --speed %.0f:\n", speed);
  if (!rc || summary.is_null()) {
    std::printf("  FAILED (exit %d): %s\n", rc.value_or(-1), send.errors().c_str());
    return;
  }
  const double tx = summary["tx_bytes"], rx = summary["rx_bytes"];
  std::printf("  result %s in %.1f s wall\n", summary.value("result", "?").c_str(),
              summary.value("seconds", 0.0));
  std::printf("  host->controller %.0f B, controller->host %.0f B: %.3f B per code\n", tx, rx,
              (tx + rx) / kCodes);
  std::printf("  heartbeats %llu, retransmitted codes %llu, underruns after first fill %u\n",
              summary.value("heartbeats", 0ull), summary.value("codes_retransmitted", 0ull),
              summary["controller"].value("underruns", 9999u));
  fs::remove_all(dir);
}

}  // namespace

int main(int argc, char** argv) {
  const double speed = argc > 1 ? std::stod(argv[1]) : 50.0;
  std::printf("bench_sender: %zu codes, target <= 0.7 B per code and 0 underruns\n", kCodes);
  print_in_process();
  print_over_pty(speed);
  return 0;
}
