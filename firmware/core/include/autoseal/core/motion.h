// Motion control: the path reference (where the tool should be, tick by tick, along the queued
// codes) and the per-axis position/velocity servo that turns reference and encoder into PWM.
// All integer fixed point (Q8 = 1/256 count), main loop only (called from Controller::control_tick).
// Positions are whole counts in int32_t (the encoders' own range: +-2^31 counts, 4.4 million steps
// at 480 counts per step); Q8 holds only the fraction along a segment, speeds and differences.
#ifndef AUTOSEAL_CORE_MOTION_H
#define AUTOSEAL_CORE_MOTION_H

#include <stdint.h>

#include "autoseal/core/code_queue.h"
#include "autoseal/core/controller_config.h"
#include "autoseal/direction_code.h"

namespace autoseal {
namespace core {

// A point of the step lattice, in steps relative to where the job started.
struct LatticePoint {
  int32_t x;
  int32_t y;
};

uint32_t isqrt32(uint32_t value);

// delta_of(code) (direction_code.h) from one table of the deltas alone, defined in motion.cpp:
// direction_code.h's table has a copy in every file that reads it (three in the AVR image's RAM
// and flash, 63 bytes each, the compass names included); this one is 18 bytes, once.
StepDelta step_delta(DirectionCode code);

// Per-axis velocity change a code boundary asks for, as a speed limit along the path (Q8).
int32_t junction_speed_limit(DirectionCode from, DirectionCode to, const ControllerConfig& config);

// The reference moves along the codes [index(), available_end) with a trapezoidal speed profile
// and look-ahead: it slows for each code boundary in view so that no axis's velocity jumps by more
// than junction_dv, and comes to rest exactly on the lattice point where the available codes end.
// Each code is one segment of counts_per_step along every moving axis, so diagonal codes drive
// both axes at the same speed: the tool follows the 45-degree line. Code 0 is a point: a stop.
class PathReference {
 public:
  static constexpr uint8_t kLookahead = 4;  // codes in view; braking from cruise needs about 1
  // The error's range: 2^22 counts, so its Q8 plus a segment's fraction stays below 2^31.
  static constexpr int32_t kErrorRangeCounts = int32_t{1} << 22;

  void reset(uint32_t first_index, uint16_t counts_per_step);

  // One control tick. `stop` brakes at full deceleration along the path (PAUSE, link lost).
  void tick(const CodeQueue& queue, uint32_t available_end, bool stop,
            const ControllerConfig& config);

  // Codes below index() have been passed by the reference.
  uint32_t index() const { return index_; }
  bool moving() const { return speed_q8_ != 0; }
  int32_t speed_q8() const { return speed_q8_; }
  // Reference position in whole counts from the job origin (the fraction dropped).
  int32_t position_x_counts() const;
  int32_t position_y_counts() const;
  // Reference minus `measured_counts` (counts from the job origin) in Q8, clamped to
  // +-kErrorRangeCounts whole counts: the servo's error, defined at any distance from the origin.
  int32_t error_x_q8(int32_t measured_counts) const {
    return error_q8(segment_start_.x, direction_x_, measured_counts);
  }
  int32_t error_y_q8(int32_t measured_counts) const {
    return error_q8(segment_start_.y, direction_y_, measured_counts);
  }
  // Reference velocity in Q8 counts per tick.
  int32_t velocity_x_q8() const { return direction_x_ * speed_q8_; }
  int32_t velocity_y_q8() const { return direction_y_ * speed_q8_; }

 private:
  int32_t segment_length_q8(DirectionCode code) const;
  int32_t error_q8(int32_t start_steps, int8_t direction, int32_t measured_counts) const;

  uint32_t index_ = 0;
  LatticePoint segment_start_ = {0, 0};
  int32_t progress_q8_ = 0;  // along the current segment
  int32_t speed_q8_ = 0;
  int8_t direction_x_ = 0;   // of the current segment, 0 when at rest between codes
  int8_t direction_y_ = 0;
  int32_t counts_per_step_ = 480;
};

// The valve's rule during a job: open while the path reference moves, closed in HOLD. One
// definition for the controller and for sealsend's prediction of the bead (--dry-run).
inline bool valve_open_for(bool holding, const PathReference& reference) {
  return !holding && reference.moving();
}

// Position loop with velocity feedforward, velocity damping, friction feedforward and a clamped,
// conditionally frozen integral (anti-windup).
class AxisServo {
 public:
  // The products' operand clamps: the error to +-512 counts and the velocities to +-64 counts per
  // tick (6 times the default motor's no-load speed), so that gain * operand stays below 2^31
  // for every gain inside its range in controller_config.h (static_asserts there).
  static constexpr int32_t kErrorClampCounts = 512;
  static constexpr int32_t kVelocityClampCounts = 64;

  void reset(int32_t measured_counts);
  // `error_q8` is reference minus measured (PathReference::error_x_q8). Returns the drive,
  // -kPwmMax..kPwmMax.
  int16_t update(int32_t error_q8, int32_t reference_velocity_q8, int32_t measured_counts,
                 const ControllerConfig& config);

  int32_t error_q8() const { return error_q8_; }       // reference - measured, last update
  __attribute__((noinline)) int32_t velocity_q8() const { return velocity_q8_; }  // filtered measured velocity

 private:
  int32_t last_counts_ = 0;
  int32_t velocity_q8_ = 0;
  int32_t integral_q8_ = 0;  // in pwm Q8
  int32_t error_q8_ = 0;
};

// The servo's products stay below 2^31 for every gain in its range (AxisServo::update).
constexpr int64_t kQ8ProductLimit = 2147483647;
static_assert(int64_t{ControllerParamRange::kp_q8_max} * AxisServo::kErrorClampCounts * 256 <=
                  kQ8ProductLimit, "kp times the clamped error");
static_assert(int64_t{ControllerParamRange::ki_q8_max} * AxisServo::kErrorClampCounts * 256 <=
                  kQ8ProductLimit, "ki times the clamped error");
static_assert(int64_t{ControllerParamRange::kd_q8_max} * 2 * AxisServo::kVelocityClampCounts * 256 <=
                  kQ8ProductLimit, "kd times the clamped velocity difference");
static_assert(int64_t{ControllerParamRange::ff_q8_max} * AxisServo::kVelocityClampCounts * 256 <=
                  kQ8ProductLimit, "ff times the clamped reference velocity");
static_assert(ControllerParamRange::cruise_speed_q8_max <= AxisServo::kVelocityClampCounts * 256,
              "the reference's speed inside the servo's velocity clamp");
static_assert(ControllerParamRange::hold_deadband_counts_max <= AxisServo::kErrorClampCounts,
              "the deadband inside the error clamp");

}  // namespace core
}  // namespace autoseal

#endif  // AUTOSEAL_CORE_MOTION_H
