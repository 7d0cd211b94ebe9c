// What the session tests against the simulated controller share: the exactly-once check, options
// with a chosen first seq, a timed log of a run for a failure's message, and the seed count.
#pragma once

#include <gtest/gtest.h>

#include <cstdlib>
#include <string>
#include <vector>

#include "autoseal/testing/recording_observer.h"
#include "autoseal/testing/simulated_line.h"

namespace autoseal::sender {

// Every index of [first, end) exactly once, in order, each with the file's code.
inline void expect_exactly_once(const std::vector<core::CodeDone>& executed,
                         const std::vector<DirectionCode>& codes,
                         uint32_t first = 0) {
  ASSERT_EQ(executed.size(), codes.size() - first);
  for (size_t i = 0; i < executed.size(); ++i) {
    ASSERT_EQ(executed[i].index, first + i) << "at row " << i;
    ASSERT_EQ(executed[i].code, codes[first + i]) << "at index " << first + i;
  }
}

inline SessionOptions options_with_seq(uint8_t seq) {
  SessionOptions o;
  o.first_seq = seq;
  return o;
}
// Prepares the machine for `job` (testing::prepare_job: the machine session's HOME when not homed
// and MOVE_TO the job's start, on a clean line, machine seqs from `seq`) and checks that it
// worked; returns the options for the job's StreamSession (seqs going on from the preparation's).
inline SessionOptions prepared(testing::SimHarness& sim, const Job& job, uint8_t seq) {
  const testing::Prepared p = testing::prepare_job(sim, job, seq);
  EXPECT_EQ(p.outcome.code, ExitCode::kDone) << "preparing the job: " << p.outcome.message;
  EXPECT_TRUE(sim.machine().controller().homed());
  return p.options;
}

// Logs, with the simulated time, a test's events, sealsend's notices, the commands it sends and
// the controller's states, for a failure's message.
class ChaosLog : public testing::RecordingObserver {
 public:
  explicit ChaosLog(testing::SimHarness& sim) : sim_(sim) {}
  void add(const std::string& line) { text += std::to_string(sim_.machine().elapsed_ms()) + " ms: " + line + "\n"; }
  void on_notice(Severity severity, const char* kind, const std::string& line) override {
    testing::RecordingObserver::on_notice(severity, kind, line);
    add(std::string(kind) + ": " + line);
  }
  void on_frame_sent(uint8_t type, uint8_t seq, std::span<const uint8_t> wire) override {
    testing::RecordingObserver::on_frame_sent(type, seq, wire);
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
  testing::SimHarness& sim_;
};


// Four seeds by default; AUTOSEAL_SEEDS=N sweeps seeds 1..N (a search for rare races, by hand).
inline uint64_t lossy_seed_count() {
  const char* text = std::getenv("AUTOSEAL_SEEDS");
  const uint64_t n = text != nullptr ? std::strtoull(text, nullptr, 10) : 0;
  return n > 0 ? n : 4;
}

}  // namespace autoseal::sender
