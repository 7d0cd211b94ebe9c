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

// 1/sqrt(2) in Q8 (0.70703): a diagonal code's axes move at this fraction of the path speed.
constexpr int32_t kInverseSqrt2Q8 = 181;

// A diagonal code moves both axes (direction codes 1, 3, 5, 7).
inline bool is_diagonal(DirectionCode code) { return (to_value(code) & 1u) != 0; }

// The path speed (Q8) at which the turn from one code to the next changes no axis's velocity by
// more than junction_dv, at most the cruise speed (0 for a stop, or in stop-and-go).
int32_t junction_speed_limit(DirectionCode from, DirectionCode to, const ControllerConfig& config);

// The reference moves along the codes [index(), available_end) with a trapezoidal profile of the
// tool's speed along the path and look-ahead: it slows for each code boundary in view so that no
// axis's velocity jumps by more than junction_dv, and comes to rest exactly on the lattice point
// where the available codes end. Each code is one segment of counts_per_step along every moving
// axis; a diagonal one is sqrt(2) times as long along the path, so its axes move at 1/sqrt(2) of
// the path speed and the tool keeps its speed on the 45-degree line. Code 0 is a point: a stop.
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
  int32_t speed_q8() const { return speed_q8_; }  // along the path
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
  int32_t velocity_x_q8() const { return direction_x_ * axis_speed_q8_; }
  int32_t velocity_y_q8() const { return direction_y_ * axis_speed_q8_; }

 private:
  int32_t segment_length_q8(DirectionCode code) const;  // along each moving axis
  static int32_t path_length_q8(DirectionCode code, int32_t axis_length_q8);
  // Each moving axis's speed along `code` at the path speed.
  int32_t axis_speed(DirectionCode code) const;
  int32_t error_q8(int32_t start_steps, int8_t direction, int32_t measured_counts) const;

  uint32_t index_ = 0;
  LatticePoint segment_start_ = {0, 0};
  int32_t progress_q8_ = 0;  // along the current segment
  int32_t speed_q8_ = 0;       // along the path
  int32_t axis_speed_q8_ = 0;  // each moving axis's along the current segment (with a direction)
  int8_t direction_x_ = 0;   // of the current segment, 0 when at rest between codes
  int8_t direction_y_ = 0;
  int32_t counts_per_step_ = 480;
};

// The valve's rule during a job: open while the job runs and the path reference moves; closed
// from the tick a PAUSE, an operator hold or a lost link starts the brake (STOPPING), through
// HOLD, so that no sealant falls while the carriage slows. One definition for the controller and
// for sealsend's prediction of the bead (--dry-run).
inline bool valve_open_for(bool running, const PathReference& reference) {
  return running && reference.moving();
}

// The servos' smoothing of a job's path reference: a point that follows the reference through a
// first-order lag of 2^kSmoothingShift control ticks. `lead_q8` is the reference's lead over the
// smoothed point (Q8 counts); the reference moved `velocity_q8` this tick. Returns how far the
// smoothed point moved, which closes 1/2^kSmoothingShift of the lead (after the reference's
// move); at rest the lead decays to zero (within 1/16 count). At a turn of the path the axes'
// velocities then change over tens of ticks instead of in one, which the motors can follow: the
// tool neither surges nor dips, and the smoothed point cuts the lattice corner by far less than
// the lead, the distance the tool covers in 2^kSmoothingShift ticks (0.33 mm at cruise).
constexpr uint8_t kSmoothingShift = 4;
inline int32_t smoothed_step(int32_t* lead_q8, int32_t velocity_q8) {
  const int32_t ahead = *lead_q8 + velocity_q8;
  const int32_t moved = ahead >> kSmoothingShift;  // arithmetic: a negative lead decays too
  *lead_q8 = ahead - moved;
  return moved;
}

// Position loop, on a job's reference smoothed (smoothed_step), with velocity feedforward,
// velocity damping, friction feedforward and a clamped, conditionally frozen integral
// (anti-windup).
class AxisServo {
 public:
  // The products' operand clamps: the error to +-512 counts and the velocities to +-64 counts per
  // tick (6 times the default motor's no-load speed), so that gain * operand stays below 2^31
  // for every gain inside its range in controller_config.h (static_asserts there).
  static constexpr int32_t kErrorClampCounts = 512;
  static constexpr int32_t kVelocityClampCounts = 64;
  // The largest error update() takes, Q8: PathReference's and TravelMove's stay within it.
  static constexpr int32_t kErrorInputLimit = (int32_t{1} << 30) + (int32_t{1} << 24);
  // The largest lead the smoothing leaves behind a reference at rest (smoothed_step: a positive
  // lead stops decaying below 2^kSmoothingShift Q8, a sixteenth of a count; a negative one
  // reaches 0).
  static constexpr int32_t kCaughtUpLeadQ8 = (int32_t{1} << kSmoothingShift) - 1;
  // The largest lead of the smoothed reference: 2^kSmoothingShift clamped moves.
  static constexpr int32_t kLeadLimit = (int32_t{1} << kSmoothingShift) * kVelocityClampCounts * 256;

  // Also ends the smoothing: a travel move, straight and ending with the motors off on its
  // target, is tracked as it is.
  void reset(int32_t measured_counts);
  // Until the next reset, track the reference smoothed (smoothed_step): a job's, whose path
  // turns at code boundaries.
  void smooth_reference() { smoothing_ = true; }
  // `error_q8` is reference minus measured (PathReference::error_x_q8) and
  // `reference_velocity_q8` the reference's move this tick; after smooth_reference() the servo
  // tracks the reference smoothed. Returns the drive, -kPwmMax..kPwmMax.
  int16_t update(int32_t error_q8, int32_t reference_velocity_q8, int32_t measured_counts,
                 const ControllerConfig& config);

  int32_t error_q8() const { return error_q8_; }  // (smoothed) reference - measured, last update
  int32_t lead_q8() const { return lead_q8_; }    // the reference's lead over the smoothed one
  __attribute__((noinline)) int32_t velocity_q8() const { return velocity_q8_; }  // filtered measured velocity

 private:
  int32_t last_counts_ = 0;
  int32_t velocity_q8_ = 0;
  int32_t integral_q8_ = 0;  // in pwm Q8
  int32_t error_q8_ = 0;
  int32_t lead_q8_ = 0;
  bool smoothing_ = false;
};

// The servo's products stay below 2^31 for every gain in its range (AxisServo::update).
constexpr int64_t kQ8ProductLimit = 2147483647;
// The reference's error less the smoothed reference's lead stays inside int32_t; the path
// reference's error (whole counts clamped, plus a segment's fraction below 2^24) is within the
// servo's input limit (TravelMove's is checked in travel_move.cpp).
static_assert(int64_t{AxisServo::kErrorInputLimit} + AxisServo::kLeadLimit <= kQ8ProductLimit,
              "the error less the lead");
static_assert(int64_t{PathReference::kErrorRangeCounts} * 256 + (int64_t{65535} * 256) <=
                  AxisServo::kErrorInputLimit, "the path reference's error");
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
