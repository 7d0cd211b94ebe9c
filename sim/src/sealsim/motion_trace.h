// sealsim's --motion-trace: the carriage sampled every 10 ms of simulated time (--motion-period-ms),
// whatever the
// controller does (homing, jogs, travel moves, jobs, idle): one CSV row
// `t_s,x_mm,y_mm,state,valve,nozzle_down` (machine mm, the state by name, valve and nozzle 0/1).
// Written through an OutputQueue like the code trace (code_trace.h): a file or pipe nobody reads
// costs rows, dropped and counted, never simulated time. It measures nothing itself.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "autoseal/messages.h"
#include "autoseal/output_queue.h"

namespace autoseal::sim {

class MotionTrace {
 public:
  static constexpr uint64_t kDefaultPeriodMs = 10;
  static constexpr uint64_t kMinPeriodMs = 1, kMaxPeriodMs = 1000;

  // Empty path: no trace. Writes the header; throws std::runtime_error when the file cannot be
  // opened for writing. `period_ms` is range-checked by the option parser.
  explicit MotionTrace(const std::string& path, uint64_t period_ms = kDefaultPeriodMs);
  ~MotionTrace();
  MotionTrace(const MotionTrace&) = delete;
  MotionTrace& operator=(const MotionTrace&) = delete;

  // Every simulated millisecond; writes a row when `elapsed_ms` is a multiple of the period.
  void sample(uint64_t elapsed_ms, double x_mm, double y_mm, ControllerState state, bool valve,
              bool nozzle_down);
  void close();
  uint64_t dropped_rows() const { return queue_ ? queue_->dropped_lines() : 0; }
  bool active() const { return queue_ != nullptr; }

 private:
  int fd_ = -1;
  uint64_t period_ms_;
  std::unique_ptr<OutputQueue> queue_;
};

}  // namespace autoseal::sim
