// The dispenser's flow (dispenser.h): the valve command delayed by the dead time of its change,
// then a first-order lag, integrated exactly over each step.
#include "autoseal/bead/dispenser.h"

#include <algorithm>
#include <cmath>

namespace autoseal::bead {

bool Dispenser::active() const { return material_open_ || !pending_.empty() || flow_ > 1e-9; }

double Dispenser::step(bool open, double dt_ms) {
  if (open != commanded_) {
    commanded_ = open;
    pending_.push_back({now_ms_ + (open ? p_.open_dead_ms : p_.close_dead_ms), open});
  }
  const double end_ms = now_ms_ + dt_ms;
  double volume = 0;
  // Integrate piecewise: up to each change the material sees within this step, then to its end.
  while (now_ms_ < end_ms) {
    double until = end_ms;
    if (!pending_.empty() && pending_.front().at_ms <= end_ms) until = std::max(now_ms_, pending_.front().at_ms);
    const double h = until - now_ms_;
    const double target = material_open_ ? p_.flow_mm3_s : 0.0;
    if (h > 0) {
      if (p_.lag_ms <= 0) {
        flow_ = target;
        volume += target * h / 1000.0;
      } else {
        // q(t) = target + (q0 - target) e^{-t/tau}: its integral over h, then q(h).
        const double decay = std::exp(-h / p_.lag_ms);
        volume += (target * h + (flow_ - target) * p_.lag_ms * (1.0 - decay)) / 1000.0;
        flow_ = target + (flow_ - target) * decay;
      }
    }
    now_ms_ = until;
    // Changes reach the material in the order they were commanded: a close that would overtake
    // an open still pending (a close dead time shorter than the open one) takes effect with it,
    // so the material always ends as last commanded.
    while (!pending_.empty() && pending_.front().at_ms <= now_ms_) {
      material_open_ = pending_.front().open;
      pending_.pop_front();
    }
    if (h <= 0 && until >= end_ms) break;
  }
  if (!material_open_ && pending_.empty() && flow_ < 1e-9) flow_ = 0;
  return volume;
}

}  // namespace autoseal::bead
