// sealsim's contour error: the distance from the carriage (the plant, sampled every millisecond of
// a job) to the planned lattice path. It needs nothing from inside the controller, so it is the
// same figure for the host core and for the image. It is not the following error (the
// controller's own reference minus its encoders, which run_stats.h keeps for the host core) and it
// does not plot anything (path_plot.h).
#pragma once

#include <cstdint>
#include <vector>

#include "autoseal/sim/path_plot.h"

namespace autoseal::sim {

// A sample taken while code k runs is measured against the segments into and out of the target
// of code k-1.
class ContourTracker {
 public:
  // A job starts with the carriage at `origin_mm` (absolute); targets are relative to it.
  void start(PlotPoint origin_mm);
  void stop();
  bool active() const { return active_; }
  PlotPoint relative(PlotPoint absolute_mm) const {
    return {absolute_mm.x_mm - origin_.x_mm, absolute_mm.y_mm - origin_.y_mm};
  }
  void sample(PlotPoint absolute_mm) {
    if (active_) pending_.push_back(relative(absolute_mm));
  }
  // A code completed with lattice target `target_mm` (relative to the job's start).
  void code_done(PlotPoint target_mm);

  double max_mm() const { return max_mm_; }
  double rms_mm() const;

 private:
  void flush(PlotPoint c);

  PlotPoint origin_{0, 0}, a_{0, 0}, b_{0, 0};
  std::vector<PlotPoint> pending_;
  bool active_ = false;
  double max_mm_ = 0;
  double sum2_ = 0;
  uint64_t samples_ = 0;
};

}  // namespace autoseal::sim
