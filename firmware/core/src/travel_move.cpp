// The travel moves' motion generator (travel_move.h): a straight line at a trapezoidal speed, the
// major axis exact in Q8, the minor axis by DDA, every division done before the move sets off.
#include "autoseal/core/travel_move.h"

#include "autoseal/core/fixed_point.h"
#include "autoseal/core/motion.h"

namespace autoseal {
namespace core {

namespace {

// a - b modulo 2^32 (encoder counts wrap), clamped to the longest move.
__attribute__((noinline)) int32_t clamped_difference(int32_t a, int32_t b) {
  const int32_t d = static_cast<int32_t>(static_cast<uint32_t>(a) - static_cast<uint32_t>(b));
  return clamp32(d, -TravelMove::kMaxLengthCounts, TravelMove::kMaxLengthCounts);
}

__attribute__((noinline)) int8_t sign_of(int32_t v) { return v > 0 ? 1 : (v < 0 ? -1 : 0); }

// error_q8's whole counts (clamped_difference) and fraction are within what the servo takes.
static_assert(int64_t{TravelMove::kMaxLengthCounts} * 256 + 255 <= AxisServo::kErrorInputLimit,
              "a travel move's error inside the servo's input limit");

}  // namespace

// The methods keep `this` a pointer (noclone: no copy specialised to the one object's address),
// so the AVR reaches the fields at small offsets from it, 2 bytes an access instead of 4.
#define AUTOSEAL_TRAVEL_METHOD __attribute__((noinline, noclone))

AUTOSEAL_TRAVEL_METHOD bool TravelMove::moving() const { return speed_q8_ != 0; }

AUTOSEAL_TRAVEL_METHOD bool TravelMove::arrived() const { return progress_q8_ == length_q8_; }

AUTOSEAL_TRAVEL_METHOD void TravelMove::hold(int32_t x, int32_t y) {
  *this = TravelMove();
  x_major_ = true;
  origin_major_ = x;
  origin_minor_ = y;
  x_ = x;
  y_ = y;
}

AUTOSEAL_TRAVEL_METHOD void TravelMove::update_position() {
  const int32_t major = origin_major_ + sign_major_ * (progress_q8_ >> 8);
  const int32_t minor = origin_minor_ + sign_minor_ * minor_done_;
  x_ = x_major_ ? major : minor;
  y_ = x_major_ ? minor : major;
}

AUTOSEAL_TRAVEL_METHOD void TravelMove::start(int32_t to_x, int32_t to_y, int32_t speed_q8, int32_t accel_q8,
                       int32_t min_speed_q8) {
  const int32_t from_x = x();
  const int32_t from_y = y();
  const int32_t dx = clamped_difference(to_x, from_x);
  const int32_t dy = clamped_difference(to_y, from_y);
  x_major_ = abs32(dx) >= abs32(dy);
  const int32_t major = x_major_ ? dx : dy;
  const int32_t minor = x_major_ ? dy : dx;
  origin_major_ = x_major_ ? from_x : from_y;
  origin_minor_ = x_major_ ? from_y : from_x;
  sign_major_ = sign_of(major);
  sign_minor_ = sign_of(minor);
  major_len_ = abs32(major);
  minor_len_ = abs32(minor);
  length_q8_ = major_len_ * 256;
  progress_q8_ = 0;
  minor_done_ = 0;
  minor_acc_ = major_len_ >> 1;  // rounds the minor axis to the nearest count
  speed_q8_ = 0;

  // The path's speed and acceleration, projected onto the major axis by the next ticks.
  minor_ratio_q15_ = 0;
  max_speed_q8_ = speed_q8;
  accel_q8_ = accel_q8;
  min_speed_q8_ = min_speed_q8;
  prepare_stage_ = kPrepareStages;
}

AUTOSEAL_TRAVEL_METHOD void TravelMove::prepare() {
  const uint8_t stage = prepare_stage_--;
  if (stage == kPrepareStages) {
    // The ratio m / M in Q15, both shifted below 2^15 first: 32-bit divisions only. M > 0: a
    // move of no length has arrived, and tick() prepares none.
    uint32_t m_big = static_cast<uint32_t>(major_len_);
    uint32_t m_small = static_cast<uint32_t>(minor_len_);
    while (m_big >= (1u << 15)) {
      m_big >>= 1;
      m_small >>= 1;
    }
    minor_ratio_q15_ = static_cast<int32_t>((m_small << 15) / m_big);  // <= 2^15
  } else if (stage == kPrepareStages - 1) {
    // Times cos = M / |(M, m)| = 1 / sqrt(1 + ratio^2).
    const uint32_t ratio = static_cast<uint32_t>(minor_ratio_q15_);
    const uint32_t hypot_q15 = isqrt32((uint32_t{1} << 30) + ratio * ratio);  // 2^15 .. 2^15 * sqrt 2
    const int32_t cos_q15 = static_cast<int32_t>((uint32_t{1} << 30) / hypot_q15);
    max_speed_q8_ = max32(1, (max_speed_q8_ * cos_q15) >> 15);
    accel_q8_ = max32(1, (accel_q8_ * cos_q15) >> 15);
    min_speed_q8_ = clamp32(min_speed_q8_, 1, max_speed_q8_);
  } else {
    // Above this remaining distance (Q8) the top speed can still brake to rest: no product needed.
    brake_free_q8_ = max_speed_q8_ * max_speed_q8_ / (2 * accel_q8_) + max_speed_q8_ + 1;
  }
}

AUTOSEAL_TRAVEL_METHOD bool TravelMove::fits(int32_t speed_q8, int32_t remaining_q8) const {
  const int32_t rest = remaining_q8 - speed_q8;
  if (rest < 0) return false;
  if (rest >= brake_free_q8_) return true;
  // Both sides below 2^30 here: speed <= 2^14, 2 * accel * rest <= max_speed^2 + 2 * accel * (max_speed + 1).
  return static_cast<uint32_t>(speed_q8) * static_cast<uint32_t>(speed_q8) <=
         2u * static_cast<uint32_t>(accel_q8_) * static_cast<uint32_t>(rest);
}

AUTOSEAL_TRAVEL_METHOD void TravelMove::tick(bool stop) {
  if (arrived()) {
    speed_q8_ = 0;
    return;
  }
  if (prepare_stage_ != 0) {
    prepare();  // at rest still; a stop meanwhile leaves it there
    return;
  }
  int32_t v = 0;
  if (stop) {
    v = max32(speed_q8_ - accel_q8_, 0);
  } else {
    const int32_t remaining = length_q8_ - progress_q8_;
    v = min32(speed_q8_ + accel_q8_, max_speed_q8_);
    if (!fits(v, remaining)) {
      v = speed_q8_;
      if (!fits(v, remaining)) v = speed_q8_ - accel_q8_;
    }
    v = max32(v, min_speed_q8_);
  }
  const int32_t whole_before = progress_q8_ >> 8;
  if (length_q8_ - progress_q8_ <= v) {
    progress_q8_ = length_q8_;  // arrives this tick, at rest exactly on the target
    v = 0;
  } else {
    progress_q8_ += v;
  }
  speed_q8_ = v;
  // The minor axis: one DDA step per whole count it moves (at most the counts per tick).
  minor_acc_ += ((progress_q8_ >> 8) - whole_before) * minor_len_;
  while (minor_acc_ >= major_len_ && minor_done_ < minor_len_) {
    minor_acc_ -= major_len_;
    ++minor_done_;
  }
  update_position();
}

AUTOSEAL_TRAVEL_METHOD int32_t TravelMove::minor_velocity() const {
  return sign_minor_ * ((speed_q8_ * minor_ratio_q15_) >> 15);
}

AUTOSEAL_TRAVEL_METHOD int32_t TravelMove::error_q8(int32_t reference, bool major, int32_t measured) const {
  const int32_t behind = clamped_difference(reference, measured);
  return behind * 256 + (major ? sign_major_ * (progress_q8_ & 0xFF) : 0);
}

}  // namespace core
}  // namespace autoseal
