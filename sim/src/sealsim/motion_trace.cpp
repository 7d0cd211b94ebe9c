// The --motion-trace CSV through its own output queue (see motion_trace.h).
#include "motion_trace.h"

#include <fcntl.h>
#include <unistd.h>

#include <cstdio>
#include <stdexcept>

namespace autoseal::sim {

namespace {

// About 25,000 rows (250 s of simulated time) may wait for a slow reader before rows are dropped.
constexpr size_t kMotionQueueBytes = 1 << 20;

}  // namespace

MotionTrace::MotionTrace(const std::string& path, uint64_t period_ms) : period_ms_(period_ms) {
  if (path.empty()) return;
  fd_ = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd_ < 0) throw std::runtime_error("cannot write motion trace " + path);
  queue_ = std::make_unique<OutputQueue>(kMotionQueueBytes);
  queue_->keep(fd_, "t_s,x_mm,y_mm,state,valve,nozzle_down\n");
}

MotionTrace::~MotionTrace() { close(); }

void MotionTrace::sample(uint64_t elapsed_ms, double x_mm, double y_mm, ControllerState state,
                         bool valve, bool nozzle_down) {
  if (!queue_ || elapsed_ms % period_ms_ != 0) return;
  char row[128];
  std::snprintf(row, sizeof row, "%.3f,%.4f,%.4f,%s,%d,%d\n", static_cast<double>(elapsed_ms) / 1000.0,
                x_mm, y_mm, controller_state_name(state), valve ? 1 : 0, nozzle_down ? 1 : 0);
  queue_->line(fd_, row);
}

void MotionTrace::close() {
  if (queue_) queue_->close();
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
}

}  // namespace autoseal::sim
