// The controller's parameters, ONE list shared by the firmware and the host: the machine's
// geometry and motor, the motion limits, the servo gains, the machine's travel, speeds and
// homing, and the safety limits. From it come the firmware's config struct and range checks
// (firmware/core/.../controller_config.h), the settings' wire ids (the position in the list: id 0
// is counts_per_rev) and EEPROM layout, sealsend's `config` names, sealsim's --config parser and
// --help, and the table in docs/architecture.md. A change of the list changes the settings'
// version (AUTOSEAL_SETTINGS_LAYOUT_VERSION), so an EEPROM written by another list reads as defaults.
#ifndef AUTOSEAL_CONTROLLER_PARAMS_H
#define AUTOSEAL_CONTROLLER_PARAMS_H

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
  /* The machine: travel (soft limits [0, travel] from machine zero), speeds, homing. */          \
  X(uint16_t, travel_x_mm, 500, 10, 2000, "X travel from machine zero: soft limits [0, travel]")  \
  X(uint16_t, travel_y_mm, 400, 10, 2000, "Y travel from machine zero: soft limits [0, travel]")  \
  X(uint16_t, travel_speed_mm_s, 20, 1, 100, "travel moves (MOVE_TO) and the fastest jog, mm/s")  \
  X(uint16_t, jog_unhomed_mm_s, 5, 1, 20, "fastest jog before homing, mm/s")                      \
  X(uint16_t, homing_seek_mm_s, 15, 1, 100, "homing's fast seek toward the min switch, mm/s")     \
  X(uint16_t, homing_feed_mm_s, 2, 1, 20, "homing's slow second approach, mm/s")                  \
  X(uint16_t, homing_backoff_um, 5000, 500, 20000, "homing: back off the switch before the slow approach, um") \
  X(uint16_t, homing_pulloff_um, 2000, 500, 20000, "machine zero this far beyond where the min switch opens, um") \
  X(uint16_t, homing_margin_mm, 20, 0, 200, "homing gives up after travel + this without the switch, mm") \
  X(uint16_t, nozzle_settle_ms, 150, 0, 2000, "nozzle lift: time to settle after moving up or down") \
  X(uint8_t, button_debounce_ms, 20, 1, 200, "an operator button must read the same this long")   \
  /* Safety. */                                                                                   \
  X(uint16_t, link_timeout_ms, 500, 50, 2000, "no host frame this long while moving: stop (a job HOLDs)") \
  X(uint16_t, corrupt_nak_interval_ms, 50, 0, 65535, "at most one NAK(corrupt) per this interval") \
  X(int32_t, following_error_limit_counts, 480, 1, 65535, "following error that faults, counts")  \
  X(int16_t, stall_pwm, 120, 1, 255, "drive magnitude that must move the axis, pwm")              \
  X(uint16_t, stall_ms, 50, 1, 65535, "that drive without an encoder edge this long: stall fault")

// Bump with every change of the list above (order, ranges, units).
#define AUTOSEAL_SETTINGS_LAYOUT_VERSION 3

#endif  // AUTOSEAL_CONTROLLER_PARAMS_H
