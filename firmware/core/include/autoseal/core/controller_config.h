// Build-time and boot-time parameters of the controller: the machine's geometry and motor, the
// motion limits, the servo gains and the safety limits, in ONE list (AUTOSEAL_CONTROLLER_PARAMS)
// from which the config struct, its range checks, sealsim's --config parser and --help, and the
// table in docs/architecture.md all come. All motion quantities are in encoder counts (x4) and
// control ticks (one tick = kControlPeriodUs). Defaults follow the domain note: 1920 counts/rev,
// 5 mm lead, 1.25 mm step (90 degrees = 480 counts), ~330 rpm no-load at 12 V.
#ifndef AUTOSEAL_CORE_CONTROLLER_CONFIG_H
#define AUTOSEAL_CORE_CONTROLLER_CONFIG_H

#include <stdint.h>

namespace autoseal {
namespace core {

constexpr uint16_t kControlPeriodUs = 1000;  // the fixed-rate control loop: 1 kHz
constexpr int16_t kPwmMax = 255;             // drive command range is -kPwmMax..kPwmMax

// Velocities are Q8 counts per tick, accelerations Q8 counts per tick per tick, gains Q8.
// X(type, name, default, min, max, meaning). The ranges are what is physically sane and what
// keeps the fixed-point math defined: the servo's gains times its clamped operands (error
// +-512 counts = 2^17 Q8, velocities +-64 counts per tick = 2^14 Q8, motion.h) stay below 2^31,
// speeds below the velocity clamp, times in ticks within 16 bits.
#define AUTOSEAL_CONTROLLER_PARAMS(X)                                                              \
  /* Geometry, reported in HELLO (counts_per_step = counts_per_rev * step_um / lead_um). */        \
  X(uint16_t, counts_per_rev, 1920, 4, 65535, "encoder counts (x4) per screw revolution")          \
  X(uint16_t, lead_um, 5000, 100, 65535, "ball-screw lead, micrometres per revolution")           \
  X(uint16_t, step_um, 1250, 1, 65535, "lattice step of one direction code, micrometres")         \
  /* Motion profile along the path. */                                                            \
  X(int32_t, cruise_speed_q8, 2048, 1, 16384, "path speed, Q8 counts per tick (2048: 8 counts/ms)") \
  X(int32_t, accel_q8, 30, 1, 16384, "path acceleration, Q8 counts per tick^2")                    \
  X(int32_t, junction_dv_q8, 1536, 0, 16384,                                                       \
    "largest per-axis velocity step at a code boundary, Q8 counts per tick")                      \
  X(int32_t, min_speed_q8, 24, 1, 16384, "crawl speed near a stop, so the reference always arrives") \
  X(bool, blend, true, 0, 1, "1: blend through lattice points; 0: stop and settle at every one")   \
  /* Completion: a code is done when each moving axis has reached (or passed) its target and */   \
  /* each still axis is within tolerance; the job's last code and stop-and-go mode also need */   \
  /* both axes within tolerance and nearly at rest. */                                            \
  X(int32_t, tolerance_counts, 24, 1, 65535, "completion tolerance, counts")                      \
  X(int32_t, settle_speed_counts, 1, 0, 64, "at rest below this speed, counts per tick")          \
  X(uint8_t, max_codes_ahead, 4, 1, 255, "codes the reference may run ahead of the last done code") \
  /* Per-axis servo: pwm = ff*v_ref + kp*e + kd*(v_ref - v) + integral (+ friction ff). */        \
  X(int32_t, ff_q8, 6180, 0, 32767, "velocity feedforward, Q8 pwm per count/tick")                \
  X(int32_t, kp_q8, 1536, 0, 16383, "position gain, Q8 pwm per count")                            \
  X(int32_t, kd_q8, 3840, 0, 32767, "velocity-error gain, Q8 pwm per count/tick")                 \
  X(int32_t, ki_q8, 64, 0, 16383, "integral gain, Q8 pwm per count per tick")                     \
  X(int32_t, integral_limit_pwm, 80, 0, 255, "anti-windup clamp of the integral, pwm")            \
  X(int32_t, friction_ff_pwm, 12, 0, 255, "added in the direction of motion while moving, pwm")   \
  X(int32_t, hold_deadband_counts, 1, 0, 512, "at rest, errors within this get no kp or ki, counts") \
  /* Safety. */                                                                                   \
  X(uint16_t, link_timeout_ms, 500, 10, 65535, "no host frame this long while RUNNING: stop, HOLD") \
  X(uint16_t, corrupt_nak_interval_ms, 50, 0, 65535, "at most one NAK(corrupt) per this interval") \
  X(int32_t, following_error_limit_counts, 480, 1, 65535, "following error that faults, counts")  \
  X(int16_t, stall_pwm, 120, 1, 255, "drive magnitude that must move the axis, pwm")              \
  X(uint16_t, stall_ms, 50, 1, 65535, "that drive without an encoder edge this long: stall fault")

struct ControllerConfig {
#define AUTOSEAL_CONFIG_FIELD(type, name, value, lo, hi, meaning) type name = value;
  AUTOSEAL_CONTROLLER_PARAMS(AUTOSEAL_CONFIG_FIELD)
#undef AUTOSEAL_CONFIG_FIELD

  constexpr uint16_t counts_per_step() const {
    return static_cast<uint16_t>(static_cast<uint32_t>(counts_per_rev) * step_um / lead_um);
  }
};

// counts_per_step must be 1..65535 (HELLO's field, the lattice's unit); checked together with
// the per-parameter ranges, as it depends on three of them.
constexpr uint32_t counts_per_step_wide(const ControllerConfig& c) {
  return static_cast<uint32_t>(c.counts_per_rev) * c.step_um / c.lead_um;
}

constexpr bool within(int32_t value, int32_t lo, int32_t hi) { return value >= lo && value <= hi; }

// True when every parameter is inside its range and counts_per_step is 1..65535.
constexpr bool in_range(const ControllerConfig& c) {
  return
#define AUTOSEAL_CONFIG_CHECK(type, name, value, lo, hi, meaning) \
  within(static_cast<int32_t>(c.name), lo, hi) &&
      AUTOSEAL_CONTROLLER_PARAMS(AUTOSEAL_CONFIG_CHECK)
#undef AUTOSEAL_CONFIG_CHECK
      counts_per_step_wide(c) >= 1 && counts_per_step_wide(c) <= 65535;
}

static_assert(in_range(ControllerConfig{}), "every default inside its range");

// Each parameter's range as constants (ControllerParamRange::kp_q8_max), for static_asserts.
struct ControllerParamRange {
#define AUTOSEAL_CONFIG_RANGE(type, name, value, lo, hi, meaning) \
  static constexpr int32_t name##_min = lo;                       \
  static constexpr int32_t name##_max = hi;
  AUTOSEAL_CONTROLLER_PARAMS(AUTOSEAL_CONFIG_RANGE)
#undef AUTOSEAL_CONFIG_RANGE
};

}  // namespace core
}  // namespace autoseal

#endif  // AUTOSEAL_CORE_CONTROLLER_CONFIG_H
