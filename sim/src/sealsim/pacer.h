// sealsim's pace: simulated time runs at --speed times the wall clock. A simulation that fell
// behind (simavr short of --speed, or the process descheduled) does not race to catch up: that
// would run faster than --speed and shrink every timeout the sender sees in wall time. It is not
// the machine's own clock (Machine::elapsed_ms, one step per simulated millisecond).
#pragma once

#include <chrono>
#include <cstdint>

namespace autoseal::sim {

class Pacer {
 public:
  using Clock = std::chrono::steady_clock;

  Pacer(double speed, Clock::time_point start) : speed_(speed), origin_(start), last_tick_(start) {}

  // Wall seconds since the last call (the first call: since `start`).
  double wall_dt(Clock::time_point now);
  // Sleeps until simulated time `elapsed_ms` is due, or returns at once if it is late (any lag
  // beyond 20 ms is forgotten). `fd`: a descriptor to sleep in ppoll on, as the loop always has.
  void wait_until_due(uint64_t elapsed_ms, int fd);

 private:
  static constexpr auto kMaxLag = std::chrono::milliseconds(20);
  double speed_;
  Clock::time_point origin_;  // wall time of simulated time 0, as paced
  Clock::time_point last_tick_;
};

}  // namespace autoseal::sim
