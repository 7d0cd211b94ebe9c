// The controller's travel moves: MOVE_TO and JOG (relative and continuous with its dead-man),
// their refusals (not homed, outside the travel, toward a pressed switch), and the control tick
// of every travel state (HOMING, MOVING, JOGGING): the motion generator (travel_move.cpp) and the
// two servos, valve closed and nozzle up throughout, the stall and following-error limits, the
// link watchdog's brake to rest. Homing's own sequence is controller_homing.cpp. One class with
// the other parts (controller.h), split by concern into files.
#include "autoseal/core/controller.h"
#include "autoseal/core/fixed_point.h"

namespace autoseal {
namespace core {

namespace {

// A continuous jog's far point, counts along its major axis (before homing there are no soft
// limits: the hard limits and the dead-man stop it).
constexpr int32_t kUnhomedJogRoom = int32_t{1} << 21;
// Braking from the jog's speed to rest within this many ticks, so kJogStopMs holds.
constexpr int32_t kJogBrakeTicks = 80;  // and 20 ms for the carriage to follow the reference
static_assert(kJogDeadManMs + kJogBrakeTicks < kJogStopMs, "the jog brakes in time");
// A carriage that has not settled this long after its reference arrived (a servo hunting on a
// machine it is not tuned for) ends the move anyway: the state must not hang.
constexpr uint16_t kSettleTicks = 1000;

}  // namespace

__attribute__((noinline)) int32_t Controller::speed_q8_from_um_s(uint32_t um_s, int32_t fastest_q8) const {
  if (um_s == 0) return fastest_q8;
  if (um_s >= units_.um_s_saturating) return fastest_q8;
  const uint32_t q8 = (um_s * units_.um_s_to_q8_q16) >> 16;  // below 2^30 here
  return q8 > static_cast<uint32_t>(fastest_q8) ? fastest_q8 : max32(1, static_cast<int32_t>(q8));
}

void Controller::begin_travel(ControllerState state) {
  if (!in_travel()) {
    // From rest: the reference starts where the carriage is.
    travel_.hold(sample_.encoder_x, sample_.encoder_y);
    reset_servos(sample_.encoder_x, sample_.encoder_y);
    limit_guard_ = sample_.switches;  // a motion away from a pressed switch (check_limits)
  }
  travel_stop_ = false;
  travel_link_lost_ = false;
  hold_reason_ = HoldReason::kNone;
  jog_pending_ = false;
  arrived_ticks_ = 0;
  enter_state(state);
}

void Controller::finish_travel() {
  drive_x_ = 0;
  drive_y_ = 0;
  travel_stop_ = false;
  jog_pending_ = false;
  enter_state(ControllerState::kIdle);
}

bool Controller::carriage_settled(int32_t x, int32_t y, int32_t tolerance) const {
  const int32_t settle_q8 = (config_.settle_speed_counts * 256) >> 2;
  if (arrived_ticks_ >= kSettleTicks) return true;
  return !magnitude_exceeds(travel_.x() - x, tolerance) &&
         !magnitude_exceeds(travel_.y() - y, tolerance) &&
         !magnitude_exceeds(servo_x_.velocity_q8(), settle_q8) &&
         !magnitude_exceeds(servo_y_.velocity_q8(), settle_q8);
}

bool Controller::execute_move_to(const MoveToMsg& m, NakReason* reason) {
  *reason = NakReason::kBadState;
  if (state_ != ControllerState::kIdle) return false;
  *reason = NakReason::kNotHomed;
  if (!homed()) return false;
  *reason = NakReason::kOutsideTravel;
  if (!inside_travel(m.x_counts, m.y_counts, false)) return false;
  const int32_t to_x = zero_x_ + m.x_counts;
  const int32_t to_y = zero_y_ + m.y_counts;
  if (toward_pressed_switch(to_x - sample_.encoder_x, to_y - sample_.encoder_y)) return false;
  // A travel longer than the generator's reach (only a geometry of hundreds of counts per um
  // gets there): refused, never cut short.
  *reason = NakReason::kBadField;
  if (!units_.moves_fit) return false;
  begin_travel(ControllerState::kMoving);
  travel_.start(to_x, to_y, speed_q8_from_um_s(m.speed_um_s, units_.travel_speed_q8),
                config_.accel_q8, config_.min_speed_q8);
  return true;
}

bool Controller::jog_target(const JogMsg& m, int32_t from_x, int32_t from_y, int32_t* to_x,
                            int32_t* to_y, NakReason* reason) const {
  *reason = NakReason::kOutsideTravel;
  const int32_t limit = TravelMove::kMaxLengthCounts;
  int32_t dx = clamp32(m.dx_counts, -limit, limit);
  int32_t dy = clamp32(m.dy_counts, -limit, limit);
  if (toward_pressed_switch(dx, dy)) return false;
  if (m.continuous != 0) {
    // Far along the direction (2^21 counts on its major axis), then into the travel on each
    // axis when homed: it stops at the soft limit, on the edge of the travel.
    const int32_t scale = kUnhomedJogRoom / max32(1, max32(abs32(dx), abs32(dy)));
    dx *= scale;
    dy *= scale;
  }
  int32_t x = from_x + dx - zero_x_;  // machine counts
  int32_t y = from_y + dy - zero_y_;
  if (homed()) {
    // A step is checked on the axes it moves: the other may rest a count outside an edge, within
    // the tolerance a move to the edge lands in, and the clamp below takes it inside.
    if (m.continuous == 0 && !inside_travel(dx != 0 ? x : 0, dy != 0 ? y : 0, false)) return false;
    x = clamp32(x, 0, units_.travel_x_counts);
    y = clamp32(y, 0, units_.travel_y_counts);
  }
  *to_x = x + zero_x_;
  *to_y = y + zero_y_;
  return true;
}

bool Controller::execute_jog(const JogMsg& m, NakReason* reason) {
  *reason = NakReason::kBadState;
  const bool jogging = state_ == ControllerState::kJogging;
  if (state_ != ControllerState::kIdle && !jogging) return false;
  if (m.dx_counts == 0 && m.dy_counts == 0) {
    if (jogging) {
      travel_stop_ = true;
      jog_pending_ = false;
    }
    return true;
  }
  // Speed 0: the fastest allowed now (the travel speed, or the unhomed jog's).
  const int32_t fastest = homed() ? units_.travel_speed_q8 : units_.jog_unhomed_q8;
  const int32_t requested = speed_q8_from_um_s(m.speed_um_s, ControllerParamRange::cruise_speed_q8_max);
  *reason = NakReason::kNotHomed;
  if (m.speed_um_s != 0 && requested > fastest) {
    if (!homed()) return false;
  }
  const int32_t from_x = jogging ? travel_.x() : sample_.encoder_x;
  const int32_t from_y = jogging ? travel_.y() : sample_.encoder_y;
  int32_t to_x = 0;
  int32_t to_y = 0;
  if (!jog_target(m, from_x, from_y, &to_x, &to_y, reason)) return false;
  if (jogging) {
    if (m.continuous != 0 && jog_continuous_ && !travel_stop_ && m.dx_counts == jog_.dx_counts &&
        m.dy_counts == jog_.dy_counts && m.speed_um_s == jog_.speed_um_s) {
      jog_refresh_tick_ = tick_;  // the dead-man's refresh
      return true;
    }
    // Another jog: brake to rest first, then start it from there (run_travel).
    travel_stop_ = true;
    jog_pending_ = true;
    jog_next_ = m;
    return true;
  }
  begin_travel(ControllerState::kJogging);
  int32_t speed = requested > fastest || m.speed_um_s == 0 ? fastest : requested;
  if (m.continuous != 0) speed = min32(speed, config_.accel_q8 * kJogBrakeTicks);
  travel_.start(to_x, to_y, speed, config_.accel_q8, config_.min_speed_q8);
  jog_ = m;
  jog_continuous_ = m.continuous != 0;
  jog_refresh_tick_ = tick_;
  return true;
}

void Controller::start_travel_axis(uint8_t axis, int32_t target, int32_t speed_q8) {
  travel_.start(axis == 0 ? target : travel_.x(), axis == 0 ? travel_.y() : target, speed_q8,
                config_.accel_q8, config_.min_speed_q8);
  travel_stop_ = false;
  arrived_ticks_ = 0;
}

ActuatorCommand Controller::run_travel() {
  if (!travel_stop_ && tick_ - last_rx_tick_ >= link_timeout_ticks_) {
    // The host is gone: brake to rest, then IDLE (a homing is abandoned, its axes not homed).
    // STATUS says why (hold_reason "link lost" until the next motion or ABORT), so the host can
    // tell this stop, which it may retry, from the abort button's, which it must not.
    travel_stop_ = true;
    travel_link_lost_ = true;
    hold_reason_ = HoldReason::kLinkLost;
    jog_pending_ = false;
  }
  if (state_ == ControllerState::kJogging && jog_continuous_ && !travel_stop_ &&
      tick_ - jog_refresh_tick_ >= kJogDeadManMs) {
    travel_stop_ = true;  // the dead-man: no refresh for kJogDeadManMs
  }
  // The nozzle is up in every travel state; nothing moves until it has settled.
  if (nozzle_settled()) travel_.tick(travel_stop_);
  if (travel_.moving() || !(travel_.arrived() || travel_stop_)) {
    arrived_ticks_ = 0;
  } else if (arrived_ticks_ < kSettleTicks) {
    ++arrived_ticks_;
  }

  const int32_t x = sample_.encoder_x;
  const int32_t y = sample_.encoder_y;
  drive_x_ = servo_x_.update(travel_.error_x_q8(x), travel_.velocity_x_q8(), x, config_);
  drive_y_ = servo_y_.update(travel_.error_y_q8(y), travel_.velocity_y_q8(), y, config_);
  if (state_ == ControllerState::kHoming) {
    homing_tick();  // its own stall and following-error handling during the seeks
  } else if (check_servo_limits(x, y)) {
    // Braked to rest, and the carriage with it (at any distance from the reference).
    const bool braked = travel_stop_ && !travel_.moving() && carriage_settled(x, y, INT32_MAX);
    if (travel_link_lost_ && braked) {
      finish_travel();
    } else if (braked && jog_pending_) {
      const JogMsg next = jog_next_;
      NakReason reason = NakReason::kBadState;
      finish_travel();
      if (!execute_jog(next, &reason)) finish_travel();
    } else if (braked || ((state_ == ControllerState::kMoving || !jog_continuous_) &&
                          travel_.arrived() &&
                          carriage_settled(x, y, config_.tolerance_counts >> 1))) {
      // A MOVE_TO and a step jog end alike, within half the tolerance: a 0.1 mm step (38
      // counts) is not up to the whole tolerance (24 counts) long.
      finish_travel();
    }
  }
  if (!in_travel()) {
    drive_x_ = 0;
    drive_y_ = 0;
  }
  return output(false);
}

}  // namespace core
}  // namespace autoseal
