// The point-to-point motion generator of travel moves (MOVE_TO, JOG, homing's segments): a
// straight line from where the reference is to a target, both axes arriving together, with a
// trapezoidal speed profile. Positions are raw encoder counts (x4), speeds Q8 counts per tick,
// like the path reference (motion.h) whose servos it drives.
//
// Cheap per tick on the AVR: the line is walked along its major axis (the one that moves more),
// whose position is exact in Q8; the minor axis follows it with an integer DDA (Bresenham's: a
// compare and a subtraction per count it moves, no division), so both land exactly on the target.
// Every division and square root (the speed and acceleration scaled from the path onto the major
// axis, the braking threshold) is done once, before the move sets off: in the first
// kPrepareStages ticks after start(), a stage a tick, so that no control pass (nor the protocol
// step of a MOVE_TO or JOG, which calls start()) carries the three divisions and the root at once.
#ifndef AUTOSEAL_CORE_TRAVEL_MOVE_H
#define AUTOSEAL_CORE_TRAVEL_MOVE_H

#include <stdint.h>

namespace autoseal {
namespace core {

class TravelMove {
 public:
  // The longest move on either axis: 2^22 counts (2^22 * 256 stays below 2^31). Longer targets
  // are cut to it (a continuous jog's far target before homing).
  static constexpr int32_t kMaxLengthCounts = int32_t{1} << 22;

  // At rest at (x, y): the reference of a servo that holds.
  void hold(int32_t x, int32_t y);
  // A straight move from the reference's point (at rest: after hold() or a finished move) to
  // (to_x, to_y) at speed_q8 along the line, accelerating and braking at accel_q8 along it.
  // min_speed_q8: the crawl near the end, so the reference always arrives. It sets off after
  // kPrepareStages ticks at rest (neither moving() nor arrived()).
  static constexpr uint8_t kPrepareStages = 3;
  void start(int32_t to_x, int32_t to_y, int32_t speed_q8, int32_t accel_q8, int32_t min_speed_q8);
  // One control tick. `stop` brakes at the move's deceleration and ends the move where it comes
  // to rest (a dead-man jog, a trip during homing, the link lost).
  void tick(bool stop);

  // Out of line: one copy of each 32-bit test for the controller's many calls.
  bool moving() const;
  // The reference is at the target (and at rest).
  bool arrived() const;
  // Reference position, whole counts.
  int32_t x() const { return x_; }
  int32_t y() const { return y_; }
  // Reference minus `measured` in Q8 (clamped to +-2^22 counts), and the reference velocity in
  // Q8 counts per tick: the servo's inputs (AxisServo::update).
  int32_t error_x_q8(int32_t measured) const { return error_q8(x_, x_major_, measured); }
  int32_t error_y_q8(int32_t measured) const { return error_q8(y_, !x_major_, measured); }
  __attribute__((noinline)) int32_t velocity_x_q8() const {
    return x_major_ ? major_velocity() : minor_velocity();
  }
  __attribute__((noinline)) int32_t velocity_y_q8() const {
    return x_major_ ? minor_velocity() : major_velocity();
  }

 private:
  void update_position();
  void prepare();  // one stage of the projection onto the major axis (prepare_stage_)
  int32_t error_q8(int32_t reference, bool major, int32_t measured) const;
  __attribute__((noinline)) int32_t major_velocity() const { return sign_major_ * speed_q8_; }
  int32_t minor_velocity() const;
  bool fits(int32_t speed_q8, int32_t remaining_q8) const;

  int32_t x_ = 0;  // the reference, whole counts
  int32_t y_ = 0;
  bool x_major_ = false;  // every default 0: hold() clears the object in one loop
  int8_t sign_major_ = 0;
  int8_t sign_minor_ = 0;
  int32_t origin_major_ = 0;
  int32_t origin_minor_ = 0;
  int32_t major_len_ = 0;     // counts
  int32_t minor_len_ = 0;     // counts
  int32_t length_q8_ = 0;     // major_len_ * 256
  int32_t progress_q8_ = 0;   // along the major axis, 0..length_q8_
  int32_t minor_done_ = 0;    // minor counts so far
  int32_t minor_acc_ = 0;     // the DDA's error term, 0..major_len_ - 1
  int32_t speed_q8_ = 0;      // along the major axis
  int32_t max_speed_q8_ = 0;  // the path speed and acceleration projected onto the major axis
                              // (the path's own while prepare_stage_ is above 1)
  int32_t accel_q8_ = 0;
  int32_t min_speed_q8_ = 0;
  int32_t minor_ratio_q15_ = 0;  // minor / major, Q15
  int32_t brake_free_q8_ = 0;    // remaining distance above which any speed can still stop
  uint8_t prepare_stage_ = 0;    // stages of prepare() still to do; 0: ready
};

}  // namespace core
}  // namespace autoseal

#endif  // AUTOSEAL_CORE_TRAVEL_MOVE_H
