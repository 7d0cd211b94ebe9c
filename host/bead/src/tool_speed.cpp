// The carriage's speed along the bead (tool_speed.h).
#include "autoseal/bead/tool_speed.h"

#include <algorithm>
#include <cmath>

namespace autoseal::bead {

void ToolSpeedProfile::start(double t_s, BeadPoint at) {
  samples_.assign(1, Sample{t_s, 0.0});
  last_ = at;
  any_laying_ = false;
  first_laying_ = last_laying_ = 0;
}

void ToolSpeedProfile::sample(double t_s, BeadPoint at, bool laying) {
  if (samples_.empty()) return;
  const double s = samples_.back().s_mm + std::hypot(at.x_mm - last_.x_mm, at.y_mm - last_.y_mm);
  last_ = at;
  samples_.push_back({t_s, s});
  if (!laying) return;
  if (!any_laying_) first_laying_ = samples_.size() - 1;
  any_laying_ = true;
  last_laying_ = samples_.size() - 1;
}

ToolSpeedFigures ToolSpeedProfile::figures() const {
  ToolSpeedFigures f;
  if (!any_laying_) return f;
  const double from = samples_[first_laying_].s_mm + kTrimMm;
  const double to = samples_[last_laying_].s_mm - kTrimMm;
  // The time the carriage's arc length reached `s`, between the samples that bracket it; the
  // samples from `i` on are searched, and `i` is left at the bracket's start.
  size_t i = first_laying_;
  const auto time_at = [&](double s) {
    while (i + 1 < last_laying_ && samples_[i + 1].s_mm < s) ++i;
    const Sample& a = samples_[i];
    const Sample& b = samples_[i + 1];
    const double span = b.s_mm - a.s_mm;
    return span <= 0 ? a.t_s : a.t_s + (b.t_s - a.t_s) * (s - a.s_mm) / span;
  };
  std::vector<double> speeds;
  double t0 = 0;
  for (double s = from; s + kWindowMm <= to; s += kWindowMm) {
    if (speeds.empty()) t0 = time_at(s);
    const double t1 = time_at(s + kWindowMm);
    if (t1 > t0) speeds.push_back(kWindowMm / (t1 - t0));
    t0 = t1;
  }
  if (speeds.empty()) return f;
  f.windows = speeds.size();
  double sum = 0, sum2 = 0;
  for (double v : speeds) sum += v;
  f.mean_mm_s = sum / static_cast<double>(speeds.size());
  for (double v : speeds) sum2 += (v - f.mean_mm_s) * (v - f.mean_mm_s);
  f.cv = std::sqrt(sum2 / static_cast<double>(speeds.size())) / f.mean_mm_s;
  const auto [lo, hi] = std::minmax_element(speeds.begin(), speeds.end());
  f.min_mm_s = *lo;
  f.max_mm_s = *hi;
  return f;
}

}  // namespace autoseal::bead
