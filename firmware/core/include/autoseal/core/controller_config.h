// Build-time and boot-time parameters of the controller: the machine's geometry and motor, the
// motion limits, the servo gains and the safety limits. All motion quantities are in encoder
// counts (x4) and control ticks (one tick = kControlPeriodUs). Defaults follow the domain note:
// 1920 counts/rev, 5 mm lead, 1.25 mm step (90 degrees = 480 counts), ~330 rpm no-load at 12 V.
#ifndef AUTOSEAL_CORE_CONTROLLER_CONFIG_H
#define AUTOSEAL_CORE_CONTROLLER_CONFIG_H

#include <stdint.h>

namespace autoseal {
namespace core {

constexpr uint16_t kControlPeriodUs = 1000;  // the fixed-rate control loop: 1 kHz
constexpr int16_t kPwmMax = 255;             // drive command range is -kPwmMax..kPwmMax

// Velocities are Q8 counts per tick, accelerations Q8 counts per tick per tick, gains Q8.
struct ControllerConfig {
  // Geometry, reported in HELLO.
  uint16_t counts_per_rev = 1920;
  uint16_t lead_um = 5000;
  uint16_t step_um = 1250;

  // Motion profile along the path.
  int32_t cruise_speed_q8 = 2048;   // 8.0 counts/ms: 76 % of the 10.56 counts/ms no-load speed
  int32_t accel_q8 = 30;            // 0.117 counts/ms^2 = 117 000 counts/s^2
  int32_t junction_dv_q8 = 1536;    // largest per-axis velocity step at a code boundary (6 counts/ms)
  int32_t min_speed_q8 = 24;        // crawl speed near a stop so the reference always arrives
  bool blend = true;                // false: stop and settle at every lattice point (baseline)

  // Completion: a code is done when each moving axis has reached (or passed) its target and each
  // still axis is within tolerance; the job's last code and stop-and-go mode also need both axes
  // within tolerance and nearly at rest.
  int32_t tolerance_counts = 24;
  int32_t settle_speed_counts = 1;  // counts per tick
  uint8_t max_codes_ahead = 4;      // how far the reference may run ahead of the last done code

  // Per-axis servo: pwm = ff*v_ref + kp*e + kd*(v_ref - v) + integral (+ friction feedforward).
  int32_t ff_q8 = 6180;            // pwm per count/tick: kPwmMax / no-load speed (10.56 counts/ms)
  int32_t kp_q8 = 1536;            // 6 pwm per count
  int32_t kd_q8 = 3840;            // 15 pwm per count/tick
  int32_t ki_q8 = 64;              // 0.25 pwm per count per tick
  int32_t integral_limit_pwm = 80; // anti-windup clamp
  int32_t friction_ff_pwm = 12;    // added in the direction of motion while the reference moves
  int32_t hold_deadband_counts = 1;

  // Safety.
  uint16_t link_timeout_ms = 500;
  uint16_t corrupt_nak_interval_ms = 50;
  int32_t following_error_limit_counts = 480;  // one step
  int16_t stall_pwm = 120;                     // drive magnitude that must move the axis
  uint16_t stall_ms = 50;   // well under the time a jammed axis needs to reach the following limit

  constexpr uint16_t counts_per_step() const {
    return static_cast<uint16_t>(static_cast<uint32_t>(counts_per_rev) * step_um / lead_um);
  }
};

}  // namespace core
}  // namespace autoseal

#endif  // AUTOSEAL_CORE_CONTROLLER_CONFIG_H
