#include "autoseal/sender/rtt_estimator.h"

#include <algorithm>

namespace autoseal::sender {

void RttEstimator::add_sample(Duration rtt) {
  if (rtt < Duration(0)) rtt = Duration(0);
  if (samples_ == 0) {
    srtt_ = rtt;
    rttvar_ = rtt / 2;
    min_ = rtt;
    max_ = rtt;
  } else {
    const Duration error = srtt_ > rtt ? srtt_ - rtt : rtt - srtt_;
    rttvar_ = (3 * rttvar_ + error) / 4;
    srtt_ = (7 * srtt_ + rtt) / 8;
    min_ = std::min(min_, rtt);
    max_ = std::max(max_, rtt);
  }
  sum_us_ += rtt.count();
  ++samples_;
}

void RttEstimator::back_off() {
  if (backoff_shift_ < 16) ++backoff_shift_;
}

Duration RttEstimator::rto() const {
  Duration base = samples_ == 0 ? initial_rto_ : srtt_ + 4 * rttvar_;
  base = std::clamp(base, min_rto_, max_rto_);
  for (int i = 0; i < backoff_shift_ && base < max_rto_; ++i) base *= 2;
  return std::min(base, max_rto_);
}

}  // namespace autoseal::sender
