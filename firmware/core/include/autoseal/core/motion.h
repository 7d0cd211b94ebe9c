// Motion control: the path reference (where the tool should be, tick by tick, along the queued
// codes) and the per-axis position/velocity servo that turns reference and encoder into PWM.
// All integer fixed point (Q8 = 1/256 count), main loop only (called from Controller::control_tick).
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

  void reset(uint32_t first_index, uint16_t counts_per_step);

  // One control tick. `stop` brakes at full deceleration along the path (PAUSE, link lost).
  void tick(const CodeQueue& queue, uint32_t available_end, bool stop,
            const ControllerConfig& config);

  // Codes below index() have been passed by the reference.
  uint32_t index() const { return index_; }
  bool moving() const { return speed_q8_ != 0; }
  int32_t speed_q8() const { return speed_q8_; }
  // Reference position (Q8 counts from the job origin) and velocity (Q8 counts per tick).
  int32_t position_x_q8() const;
  int32_t position_y_q8() const;
  int32_t velocity_x_q8() const { return direction_x_ * speed_q8_; }
  int32_t velocity_y_q8() const { return direction_y_ * speed_q8_; }

 private:
  int32_t segment_length_q8(DirectionCode code) const;

  uint32_t index_ = 0;
  LatticePoint segment_start_ = {0, 0};
  int32_t progress_q8_ = 0;  // along the current segment
  int32_t speed_q8_ = 0;
  int8_t direction_x_ = 0;   // of the current segment, 0 when at rest between codes
  int8_t direction_y_ = 0;
  int32_t counts_per_step_ = 480;
};

// Position loop with velocity feedforward, velocity damping, friction feedforward and a clamped,
// conditionally frozen integral (anti-windup).
class AxisServo {
 public:
  void reset(int32_t measured_counts);
  // Returns the drive, -kPwmMax..kPwmMax.
  int16_t update(int32_t reference_q8, int32_t reference_velocity_q8, int32_t measured_counts,
                 const ControllerConfig& config);

  int32_t error_q8() const { return error_q8_; }       // reference - measured, last update
  int32_t velocity_q8() const { return velocity_q8_; }  // filtered measured velocity

 private:
  int32_t last_counts_ = 0;
  int32_t velocity_q8_ = 0;
  int32_t integral_q8_ = 0;  // in pwm Q8
  int32_t error_q8_ = 0;
};

}  // namespace core
}  // namespace autoseal

#endif  // AUTOSEAL_CORE_MOTION_H
