// sealsim's --trace: one CSV row per executed code, written through an OutputQueue, so a trace
// file or pipe that is not read never stalls the simulation (rows it cannot take are dropped and
// counted for the stats). It is not the plot (path_plot.h) and it measures nothing itself.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "autoseal/core/controller.h"
#include "autoseal/output_queue.h"

namespace autoseal::sim {

class CodeTrace {
 public:
  // Empty path: no trace. Writes the header; throws std::runtime_error when the file cannot be
  // opened for writing.
  explicit CodeTrace(const std::string& path);
  // close().
  ~CodeTrace();
  CodeTrace(const CodeTrace&) = delete;
  CodeTrace& operator=(const CodeTrace&) = delete;

  // Code `done` completed at `time_s` of simulated time in session `session_id` with the
  // carriage at (x_mm, y_mm), machine mm; its target is in steps from machine zero.
  void row(const core::CodeDone& done, double x_mm, double y_mm, double time_s, uint32_t session_id);
  // Waits until every row queued is in the file, or its reader is gone; then closes it.
  void close();
  uint64_t dropped_rows() const { return queue_ ? queue_->dropped_lines() : 0; }

 private:
  int fd_ = -1;
  std::unique_ptr<OutputQueue> queue_;
};

}  // namespace autoseal::sim
