// Motion control (motion.h): the path reference's speed profile along the queued codes and the
// per-axis servo, in integer fixed point. The resets the controller calls from several places
// are noinline: on the AVR an inlined copy of their 32-bit stores is ~100 bytes each.
// (segment_length_q8 and junction_speed_limit stay inline: out of line, PathReference::tick's
// look-ahead loop made the worst control pass thousands of cycles longer.)
// PathReference::tick is also noclone, so that it reaches its fields at small offsets from `this`
// (2 bytes an access instead of 4).
#include "autoseal/core/motion.h"

#include "autoseal/core/fixed_point.h"
#include "autoseal/core/flash_table.h"

namespace autoseal {
namespace core {

namespace {

__attribute__((noinline)) uint32_t square_saturated(int32_t v) {
  const uint32_t u = static_cast<uint32_t>(v < 0 ? 0 : v);
  return u > 0xFFFFu ? UINT32_MAX : u * u;
}

// 2 * a * distance, saturated: the squared speed shed braking at `accel` over `distance`.
uint32_t braking_room(int32_t accel, int32_t distance) {
  if (distance <= 0) return 0;
  const uint32_t a2 = 2u * static_cast<uint32_t>(accel);
  const uint32_t d = static_cast<uint32_t>(distance);
  // Small operands cannot overflow the product: skip the (slow, on the AVR) division check.
  if (a2 <= 0xFFu && d <= 0xFFFFFFu) return a2 * d;  // a product below 2^32
  return (a2 != 0 && d > UINT32_MAX / a2) ? UINT32_MAX : a2 * d;
}

constexpr StepDelta kStepDeltas[kDirectionCodeCount] = {
    {0, 0}, {-1, 1}, {0, 1}, {1, 1}, {1, 0}, {1, -1}, {0, -1}, {-1, -1}, {-1, 0}};

constexpr bool step_deltas_match(uint8_t value) {
  return value == kDirectionCodeCount ||
         (kStepDeltas[value].dx == kDirectionCodeTable[value].delta.dx &&
          kStepDeltas[value].dy == kDirectionCodeTable[value].delta.dy &&
          step_deltas_match(static_cast<uint8_t>(value + 1)));
}
static_assert(step_deltas_match(0), "kStepDeltas is direction_code.h's table's deltas");

// At path speed v an axis moves at v along a straight code and v/sqrt(2) along a diagonal one, so
// a turn changes some axis's velocity by a factor times v: 45 degrees 1/sqrt(2); 90 degrees 1
// (from a straight code) or sqrt(2) (from a diagonal one); 135 degrees 1 + 1/sqrt(2); 180 degrees
// 2 or sqrt(2). The inverse of that factor, by the turn in steps of 45 degrees (1..4) and
// whether the code turned from is diagonal: the path speed that changes no axis's velocity by
// more than junction_dv is junction_dv times it. In Q7, a byte each: sqrt(2) 181 (1.4141),
// 1 128, 1/sqrt(2) 91 (0.7109, half a percent high), 1/(1 + 1/sqrt(2)) 75 (0.5859), 1/2 64.
const uint8_t kTurnInverseQ7[5][2] AUTOSEAL_FLASH = {
    {0, 0}, {181, 181}, {128, 91}, {75, 75}, {64, 91}};

// A servo gain as the 16-bit number its range makes it (controller_params.h): avr-gcc multiplies
// a 16-bit by a 32-bit operand in a shorter routine than two 32-bit ones.
inline int32_t gain16(int32_t gain) { return static_cast<int16_t>(gain); }
static_assert(ControllerParamRange::ff_q8_max <= INT16_MAX && ControllerParamRange::kp_q8_max <= INT16_MAX &&
                  ControllerParamRange::kd_q8_max <= INT16_MAX && ControllerParamRange::ki_q8_max <= INT16_MAX &&
                  ControllerParamRange::ff_q8_min >= 0 && ControllerParamRange::kp_q8_min >= 0 &&
                  ControllerParamRange::kd_q8_min >= 0 && ControllerParamRange::ki_q8_min >= 0,
              "the servo gains fit in 16 bits");

}  // namespace

__attribute__((noinline)) StepDelta step_delta(DirectionCode code) { return kStepDeltas[to_value(code)]; }

__attribute__((noinline)) uint32_t isqrt32(uint32_t value) {
  uint32_t root = 0;
  uint32_t bit = 1ul << 30;
  while (bit > value) bit >>= 2;
  while (bit != 0) {
    if (value >= root + bit) {
      value -= root + bit;
      root = (root >> 1) + bit;
    } else {
      root >>= 1;
    }
    bit >>= 2;
  }
  return root;
}

int32_t junction_speed_limit(DirectionCode from, DirectionCode to, const ControllerConfig& config) {
  if (!config.blend || from == DirectionCode::kStop || to == DirectionCode::kStop) {
    return 0;
  }
  // The codes' values go clockwise in 45-degree steps, the odd ones diagonal: the turn between
  // two codes is their difference modulo 8, folded to 0..4 steps of 45 degrees.
  const uint8_t from_value = to_value(from);
  const uint8_t k = static_cast<uint8_t>(static_cast<uint8_t>(to_value(to) - from_value) & 7u);
  if (k == 0) {
    return config.cruise_speed_q8;
  }
  const uint8_t turn = k > 4 ? static_cast<uint8_t>(8 - k) : k;
  uint8_t inverse_q7 = 0;
  flash_copy(&inverse_q7, &kTurnInverseQ7[turn][from_value & 1u], sizeof inverse_q7);
  return min32(config.cruise_speed_q8, (config.junction_dv_q8 * inverse_q7) >> 7);
}

__attribute__((noinline)) void PathReference::reset(uint32_t first_index, uint16_t counts_per_step) {
  index_ = first_index;
  segment_start_ = {0, 0};
  progress_q8_ = 0;
  speed_q8_ = 0;
  direction_x_ = 0;
  direction_y_ = 0;
  counts_per_step_ = counts_per_step;
}

int32_t PathReference::segment_length_q8(DirectionCode code) const {
  return code == DirectionCode::kStop ? 0 : counts_per_step_ * 256;
}

__attribute__((noinline)) int32_t PathReference::axis_speed(DirectionCode code) const {
  return is_diagonal(code) ? (speed_q8_ * kInverseSqrt2Q8) >> 8 : speed_q8_;
}

// A diagonal code's path length, sqrt(2) times its axes' (181/128 of it, in unsigned arithmetic:
// 65535 counts per step in Q8 times 181 is below 2^32).
__attribute__((noinline)) int32_t PathReference::path_length_q8(DirectionCode code,
                                                                int32_t axis_length_q8) {
  return is_diagonal(code) ? static_cast<int32_t>((static_cast<uint32_t>(axis_length_q8) *
                                                   static_cast<uint32_t>(kInverseSqrt2Q8)) >> 7)
                           : axis_length_q8;
}

int32_t PathReference::position_x_counts() const {
  return segment_start_.x * counts_per_step_ + direction_x_ * (progress_q8_ >> 8);
}

int32_t PathReference::position_y_counts() const {
  return segment_start_.y * counts_per_step_ + direction_y_ * (progress_q8_ >> 8);
}

// Not inlined: one copy for both axes (34 bytes of the AVR's flash).
__attribute__((noinline)) int32_t PathReference::error_q8(int32_t start_steps, int8_t direction,
                                                          int32_t measured_counts) const {
  // The whole-count part in counts (where positions live), the fraction added in Q8 only after
  // the difference is clamped: no Q8 position, so no overflow however far the job has gone. The
  // difference is taken modulo 2^32, like the encoder counts themselves.
  const int32_t start_counts = start_steps * counts_per_step_;
  const int32_t behind = static_cast<int32_t>(static_cast<uint32_t>(start_counts) -
                                              static_cast<uint32_t>(measured_counts));
  const int32_t counts = clamp32(behind, -kErrorRangeCounts, kErrorRangeCounts);
  return counts * 256 + direction * progress_q8_;
}

__attribute__((noinline, noclone)) void PathReference::tick(const CodeQueue& queue, uint32_t available_end, bool stop,
                         const ControllerConfig& config) {
  if (index_ >= available_end) {
    speed_q8_ = 0;
    direction_x_ = 0;
    direction_y_ = 0;
    return;
  }
  DirectionCode current = queue.at(index_);
  if (stop) {
    speed_q8_ = max32(speed_q8_ - config.accel_q8, 0);
  } else {
    // The lowest of the speeds each boundary in view allows, compared squared: the square root
    // is monotonic, so one root of the smallest square is the smallest root (exactly, in
    // integers), and a boundary whose braking room alone is above that smallest square, like
    // every one after it, cannot lower it.
    uint32_t allowed2 = square_saturated(config.cruise_speed_q8);
    int32_t distance = path_length_q8(current, segment_length_q8(current) - progress_q8_);
    DirectionCode previous = current;
    uint8_t seen = 1;
    for (uint32_t next = index_ + 1;; ++next, ++seen) {
      const uint32_t brake = braking_room(config.accel_q8, distance);
      if (brake >= allowed2) break;
      const bool available = next < available_end && seen < kLookahead;
      const DirectionCode following = available ? queue.at(next) : DirectionCode::kStop;
      const int32_t limit = available ? junction_speed_limit(previous, following, config) : 0;
      // limit^2 + 2 * a * distance, saturated: the square of the top speed now that still
      // allows slowing to `limit` over `distance`.
      const uint32_t v2 = square_saturated(limit);
      const uint32_t reachable2 = brake > UINT32_MAX - v2 ? UINT32_MAX : v2 + brake;
      if (reachable2 < allowed2) allowed2 = reachable2;
      if (!available) break;
      distance += path_length_q8(following, segment_length_q8(following));
      previous = following;
    }
    // allowed2 starts at the cruise speed squared, so its root is at most the cruise speed.
    const int32_t allowed = max32(static_cast<int32_t>(isqrt32(allowed2)), config.min_speed_q8);
    speed_q8_ = min32(speed_q8_ + config.accel_q8, allowed);
  }
  axis_speed_q8_ = axis_speed(current);
  progress_q8_ += axis_speed_q8_;
  // Pass every segment the reference finished this tick (several only for zero-length stops).
  while (progress_q8_ >= segment_length_q8(current)) {
    const StepDelta d = step_delta(current);
    progress_q8_ -= segment_length_q8(current);
    segment_start_.x += d.dx;
    segment_start_.y += d.dy;
    ++index_;
    if (index_ >= available_end) {
      // At the end of what may be run: rest exactly on the lattice point.
      progress_q8_ = 0;
      speed_q8_ = 0;
      direction_x_ = 0;
      direction_y_ = 0;
      return;
    }
    current = queue.at(index_);
    axis_speed_q8_ = axis_speed(current);
  }
  direction_x_ = step_delta(current).dx;
  direction_y_ = step_delta(current).dy;
  if (speed_q8_ == 0 && progress_q8_ == 0) {
    direction_x_ = 0;
    direction_y_ = 0;
  }
}

__attribute__((noinline)) void AxisServo::reset(int32_t measured_counts) {
  last_counts_ = measured_counts;
  velocity_q8_ = 0;
  integral_q8_ = 0;
  error_q8_ = 0;
  lead_q8_ = 0;
  smoothing_ = false;
}

int16_t AxisServo::update(int32_t error_q8, int32_t reference_velocity_q8, int32_t measured_counts,
                          const ControllerConfig& config) {
  // An encoder step above the clamp in one tick is a fault a few ticks later anyway (the
  // following error); the clamp keeps the filter and the kd product in range until then.
  // The difference modulo 2^32, as the encoder counts wrap (GCC converts to signed modulo 2^32).
  const int32_t moved = static_cast<int32_t>(static_cast<uint32_t>(measured_counts) -
                                             static_cast<uint32_t>(last_counts_));
  const int32_t step = clamp32(moved, -kVelocityClampCounts, kVelocityClampCounts);
  last_counts_ = measured_counts;
  velocity_q8_ = div_pow2<2>(3 * velocity_q8_ + step * 256);

  // Errors beyond +-512 counts are a fault a tick later anyway; the clamps keep the kp, ki, kd and
  // ff products in range for every gain inside its ControllerConfig range (controller_config.h).
  const int32_t kErrorClamp = kErrorClampCounts * 256;
  const int32_t kVelocityClamp = kVelocityClampCounts * 256;
  // The servo tracks the reference smoothed (smoothed_step). Its move is clamped before it is
  // smoothed, so the lead stays within kLeadLimit and taking it off an error within
  // kErrorInputLimit cannot overflow (static_asserts below the class).
  int32_t reference_velocity = clamp32(reference_velocity_q8, -kVelocityClamp, kVelocityClamp);
  if (smoothing_) reference_velocity = smoothed_step(&lead_q8_, reference_velocity);
  error_q8_ = error_q8 - lead_q8_;
  const int32_t error = clamp32(error_q8_, -kErrorClamp, kErrorClamp);
  const bool holding = reference_velocity == 0 &&
                       !magnitude_exceeds(error, config.hold_deadband_counts * 256);

  int32_t out_q8 = div_pow2<8>(gain16(config.ff_q8) * reference_velocity);
  out_q8 += holding ? 0 : div_pow2<8>(gain16(config.kp_q8) * error);
  out_q8 += div_pow2<8>(gain16(config.kd_q8) * (reference_velocity - velocity_q8_));
  if (reference_velocity > 0) out_q8 += config.friction_ff_pwm * 256;
  if (reference_velocity < 0) out_q8 -= config.friction_ff_pwm * 256;

  const int32_t limit_q8 = static_cast<int32_t>(kPwmMax) * 256;
  const int32_t unclamped = out_q8 + integral_q8_;
  const bool saturated_with_error = (unclamped >= limit_q8 && error > 0) ||
                                    (unclamped <= -limit_q8 && error < 0);
  if (!holding && !saturated_with_error) {
    const int32_t integral_limit = config.integral_limit_pwm * 256;
    integral_q8_ = clamp32(integral_q8_ + div_pow2<8>(gain16(config.ki_q8) * error), -integral_limit,
                           integral_limit);
  }
  const int32_t pwm = clamp32(div_pow2<8>(out_q8 + integral_q8_), -kPwmMax, kPwmMax);
  return static_cast<int16_t>(pwm);
}

}  // namespace core
}  // namespace autoseal
