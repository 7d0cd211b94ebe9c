// The carriage against the planned lattice path (see contour_tracker.h).
#include "contour_tracker.h"

#include <algorithm>
#include <cmath>

namespace autoseal::sim {

namespace {

double segment_distance(PlotPoint p, PlotPoint a, PlotPoint b) {
  const double dx = b.x_mm - a.x_mm, dy = b.y_mm - a.y_mm;
  const double len2 = dx * dx + dy * dy;
  double t = len2 > 0 ? ((p.x_mm - a.x_mm) * dx + (p.y_mm - a.y_mm) * dy) / len2 : 0.0;
  t = std::clamp(t, 0.0, 1.0);
  return std::hypot(p.x_mm - (a.x_mm + t * dx), p.y_mm - (a.y_mm + t * dy));
}

}  // namespace

void ContourTracker::start(PlotPoint origin_mm) {
  origin_ = origin_mm;
  a_ = b_ = {0, 0};
  pending_.clear();
  active_ = true;
}

void ContourTracker::stop() {
  flush(b_);
  active_ = false;
}

void ContourTracker::code_done(PlotPoint target_mm) {
  if (!active_) return;
  flush(target_mm);
  a_ = b_;
  b_ = target_mm;
}

double ContourTracker::rms_mm() const {
  return samples_ ? std::sqrt(sum2_ / static_cast<double>(samples_)) : 0.0;
}

void ContourTracker::flush(PlotPoint c) {
  for (const PlotPoint& p : pending_) {
    const double e = std::min(segment_distance(p, a_, b_), segment_distance(p, b_, c));
    max_mm_ = std::max(max_mm_, e);
    sum2_ += e * e;
    ++samples_;
  }
  pending_.clear();
}

}  // namespace autoseal::sim
