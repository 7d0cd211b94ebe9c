// The carriage's speed along its own path while it lays a bead: the arc length from the first to
// the last millisecond the valve was open, the first and last kTrimMm left out (the run-up and
// the stop), cut into windows of kWindowMm, each window's speed its length over the time the
// carriage took to cover it. Their spread is the figure a constant tool speed is judged by.
#pragma once

#include <cstddef>
#include <vector>

#include "autoseal/bead/bead_profile.h"

namespace autoseal::bead {

struct ToolSpeedFigures {
  size_t windows = 0;       // 0: the bead was too short to judge (under 2 * kTrimMm + kWindowMm)
  double mean_mm_s = 0;
  double cv = 0;            // standard deviation over mean, of the windows' speeds
  double min_mm_s = 0, max_mm_s = 0;
};

class ToolSpeedProfile {
 public:
  static constexpr double kWindowMm = 2.0;
  static constexpr double kTrimMm = 10.0;

  // A new bead: the job starts with the carriage at `at`, at time `t_s`.
  void start(double t_s, BeadPoint at);
  // The carriage at `at` at time `t_s` (later than the last call's); `laying`: the valve is open.
  void sample(double t_s, BeadPoint at, bool laying);
  ToolSpeedFigures figures() const;

 private:
  struct Sample {
    double t_s;
    double s_mm;  // the carriage's arc length since the job started
  };
  std::vector<Sample> samples_;
  BeadPoint last_;
  size_t first_laying_ = 0, last_laying_ = 0;
  bool any_laying_ = false;
};

}  // namespace autoseal::bead
