// The --trace CSV through its own output queue (see code_trace.h).
#include "code_trace.h"

#include <fcntl.h>
#include <unistd.h>

#include <cstdio>
#include <stdexcept>

namespace autoseal::sim {

namespace {

// About 16,000 rows may wait for a slow trace reader before rows are dropped.
constexpr size_t kTraceQueueBytes = 1 << 20;

}  // namespace

CodeTrace::CodeTrace(const std::string& path) {
  if (path.empty()) return;
  fd_ = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd_ < 0) throw std::runtime_error("cannot write trace " + path);
  queue_ = std::make_unique<OutputQueue>(kTraceQueueBytes);
  queue_->keep(fd_, "index,code,target_x_steps,target_y_steps,x_mm,y_mm,t_s,session\n");
}

CodeTrace::~CodeTrace() { close(); }

void CodeTrace::row(const core::CodeDone& done, double x_mm, double y_mm, double time_s,
                    uint32_t session_id) {
  if (!queue_) return;
  char row[160];
  std::snprintf(row, sizeof row, "%u,%u,%d,%d,%.4f,%.4f,%.3f,%08x\n", done.index,
                to_value(done.code), done.target.x, done.target.y, x_mm, y_mm, time_s, session_id);
  queue_->line(fd_, row);
}

void CodeTrace::close() {
  if (queue_) queue_->close();
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
}

}  // namespace autoseal::sim
