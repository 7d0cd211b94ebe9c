// Simulated time at --speed times the wall clock (see pacer.h).
#include "pacer.h"

#include <poll.h>
#include <time.h>

namespace autoseal::sim {

double Pacer::wall_dt(Clock::time_point now) {
  const double dt = std::chrono::duration<double>(now - last_tick_).count();
  last_tick_ = now;
  return dt;
}

void Pacer::wait_until_due(uint64_t elapsed_ms, int fd) {
  const auto due = origin_ + std::chrono::duration_cast<Clock::duration>(
                                 std::chrono::duration<double, std::milli>(
                                     static_cast<double>(elapsed_ms) / speed_));
  const auto after = Clock::now();
  if (after - due > kMaxLag) origin_ += (after - due) - kMaxLag;
  if (due > after) {
    const auto wait = std::chrono::duration_cast<std::chrono::nanoseconds>(due - after);
    timespec ts{static_cast<time_t>(wait.count() / 1'000'000'000),
                static_cast<long>(wait.count() % 1'000'000'000)};
    pollfd pfd{fd, 0, 0};
    ppoll(&pfd, 1, &ts, nullptr);
  }
}

}  // namespace autoseal::sim
