// sealsim's bead model (bead_recorder.h).
#include "bead_recorder.h"

#include <cstdio>

#include "autoseal/bead/bead_plot.h"

namespace autoseal::sim {

BeadRecorder::BeadRecorder(const bead::DispenserParams& dispenser, double bead_mm_s)
    : dispenser_(dispenser),
      nominal_mm3_per_mm_(bead_mm_s > 0 ? dispenser.flow_mm3_s / bead_mm_s : 0),
      bead_mm_s_(bead_mm_s) {}

void BeadRecorder::job_started(double t_s, bead::BeadPoint carriage) {
  bead_.start(carriage);
  tool_speed_.start(t_s, carriage);
  start_.reset();
}

void BeadRecorder::code_done(core::LatticePoint start, core::LatticePoint target) {
  if (!start_) start_ = start;
  last_target_ = target;
}

void BeadRecorder::job_ended() {
  if (bead_.started()) bead_.end_path();
}

void BeadRecorder::sample(double t_s, bool valve_open, bead::BeadPoint carriage) {
  const double volume = dispenser_.step(valve_open, 1.0);
  bead_.deposit(carriage, volume);
  if (!bead_.path_ended()) tool_speed_.sample(t_s, carriage, valve_open);
}

bead::BeadFigures BeadRecorder::figures() const {
  const bool closed = start_ && start_->x == last_target_.x && start_->y == last_target_.y;
  return bead_.figures(nominal_mm3_per_mm_, closed);
}

std::string BeadRecorder::stats_text() const {
  if (!bead_.started()) return "  bead:                no job\n";
  const bead::BeadFigures f = figures();
  char buf[1024];
  if (!f.any) {
    std::snprintf(buf, sizeof buf, "  bead:                none laid (%.1f mm of path, the valve never let material out)\n",
                  f.length_mm);
    return buf;
  }
  int n = std::snprintf(
      buf, sizeof buf,
      "  bead:                %.1f mm of path, nominal %.3f mm^3/mm (flow %.1f mm^3/s at %.1f mm/s); "
      "volume per mm CV %.1f %%, min %.2f, max %.2f of nominal; %zu blob and %zu gap bins of %.1f mm "
      "(over %.1f, under %.1f of nominal)\n",
      f.length_mm, f.nominal_mm3_per_mm, dispenser_.params().flow_mm3_s, bead_mm_s_, 100 * f.cv,
      f.min_ratio, f.max_ratio, f.blobs, f.gaps, bead::BeadProfile::kBinMm, bead::BeadProfile::kBlobRatio,
      bead::BeadProfile::kGapRatio);
  const bead::ToolSpeedFigures v = tool_speed_.figures();
  if (n > 0 && static_cast<size_t>(n) < sizeof buf) {
    n += v.windows == 0
             ? std::snprintf(buf + n, sizeof buf - static_cast<size_t>(n),
                             "  tool speed:          bead too short to judge (under %.0f mm)\n",
                             2 * bead::ToolSpeedProfile::kTrimMm + bead::ToolSpeedProfile::kWindowMm)
             : std::snprintf(buf + n, sizeof buf - static_cast<size_t>(n),
                             "  tool speed:          CV %.1f %% over %zu windows of %.0f mm (%.0f mm left out at "
                             "each end); mean %.2f, min %.2f, max %.2f mm/s (set %.1f)\n",
                             100 * v.cv, v.windows, bead::ToolSpeedProfile::kWindowMm,
                             bead::ToolSpeedProfile::kTrimMm, v.mean_mm_s, v.min_mm_s, v.max_mm_s, bead_mm_s_);
  }
  if (n > 0 && static_cast<size_t>(n) < sizeof buf) {
    if (f.closed) {
      std::snprintf(buf + n, sizeof buf - static_cast<size_t>(n),
                    "  bead closure:        gap %.1f mm, excess %.1f mm, max %.2f of nominal (within %.0f mm "
                    "of the start); %.2f mm^3 after the carriage stopped\n",
                    f.closure_gap_mm, f.closure_excess_mm, f.closure_max_ratio, bead::BeadProfile::kClosureMm,
                    f.after_end_mm3);
    } else {
      std::snprintf(buf + n, sizeof buf - static_cast<size_t>(n),
                    "  bead closure:        open path; %.2f mm^3 after the carriage stopped\n", f.after_end_mm3);
    }
  }
  return buf;
}

void BeadRecorder::write_csv(const std::string& path) const { bead_.write_csv(path, nominal_mm3_per_mm_); }

bool BeadRecorder::write_plot(const std::string& path) const {
  if (!bead_.started()) return false;
  bead::write_bead_plot(bead_, figures(), path);
  return true;
}

}  // namespace autoseal::sim
