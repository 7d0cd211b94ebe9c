// Round-trip time estimate and retransmission timeout as docs/protocol.md rule 4 asks: smoothed
// RTT + 4 x mean deviation (RFC 6298), clamped to [min_rto, max_rto], doubled on each consecutive
// expiry. Pure arithmetic on durations, so tests drive it with any numbers.
#ifndef AUTOSEAL_SENDER_RTT_ESTIMATOR_H
#define AUTOSEAL_SENDER_RTT_ESTIMATOR_H

#include <chrono>
#include <cstdint>

namespace autoseal::sender {

using Duration = std::chrono::microseconds;

class RttEstimator {
 public:
  RttEstimator(Duration initial_rto, Duration min_rto, Duration max_rto)
      : initial_rto_(initial_rto), min_rto_(min_rto), max_rto_(max_rto) {}

  // One measured round trip (of a frame sent once: Karn's rule is the caller's job).
  void add_sample(Duration rtt);
  // The timer expired: the next timeout is twice as long (up to max_rto).
  void back_off();
  // New data was acknowledged: the back-off ends.
  void clear_back_off() { backoff_shift_ = 0; }

  Duration rto() const;
  bool has_samples() const { return samples_ > 0; }
  Duration srtt() const { return srtt_; }
  Duration rttvar() const { return rttvar_; }
  Duration min_sample() const { return min_; }
  Duration max_sample() const { return max_; }
  Duration mean_sample() const { return samples_ ? Duration(sum_us_ / static_cast<int64_t>(samples_)) : Duration(0); }
  uint64_t samples() const { return samples_; }

 private:
  Duration initial_rto_;
  Duration min_rto_;
  Duration max_rto_;
  Duration srtt_{0};
  Duration rttvar_{0};
  Duration min_{0};
  Duration max_{0};
  int64_t sum_us_ = 0;
  uint64_t samples_ = 0;
  int backoff_shift_ = 0;
};

}  // namespace autoseal::sender

#endif  // AUTOSEAL_SENDER_RTT_ESTIMATOR_H
