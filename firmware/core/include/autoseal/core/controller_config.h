// Build-time and boot-time parameters of the controller: the machine's geometry and motor, the
// motion limits, the servo gains and the safety limits, in ONE list (AUTOSEAL_CONTROLLER_PARAMS)
// from which the config struct, its range checks, sealsim's --config parser and --help, and the
// table in docs/architecture.md all come. All motion quantities are in encoder counts (x4) and
// control ticks (one tick = kControlPeriodUs). Defaults follow the domain note: 1920 counts/rev,
// 5 mm lead, 1.25 mm step (90 degrees = 480 counts), ~330 rpm no-load at 12 V.
#ifndef AUTOSEAL_CORE_CONTROLLER_CONFIG_H
#define AUTOSEAL_CORE_CONTROLLER_CONFIG_H

#include <stdint.h>

#include "autoseal/controller_params.h"

namespace autoseal {
namespace core {

constexpr uint16_t kControlPeriodUs = 1000;  // the fixed-rate control loop: 1 kHz
constexpr int16_t kPwmMax = 255;             // drive command range is -kPwmMax..kPwmMax
static_assert(kControlPeriodUs == 1000, "settings in ms are control ticks");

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

// The fastest reference speed, Q8 counts per tick: the servo's velocity clamp
// (AxisServo::kVelocityClampCounts * 256; controller_settings.cpp static_asserts they agree).
constexpr int32_t kMaxSpeedQ8 = 64 * 256;

// A speed setting in mm/s as Q8 counts per tick: mm/s is um per ms (one tick), so
// mm_s * counts_per_rev * 256 / lead_um. At most 100 * 65535 * 256 < 2^32 for speeds in range.
constexpr uint32_t speed_q8_of_mm_s(uint16_t mm_s, const ControllerConfig& c) {
  return static_cast<uint32_t>(mm_s) * c.counts_per_rev * 256u / c.lead_um;
}
// The other way, for the host only (sealsim's bead, sealsend's prediction; the AVR's double is a
// 32-bit float): a speed in Q8 counts per tick as mm/s, counts per ms times um per count.
constexpr double mm_s_of_speed_q8(int32_t speed_q8, const ControllerConfig& c) {
  return static_cast<double>(speed_q8) / 256.0 * c.lead_um / c.counts_per_rev;
}
// A length in mm (travel plus the homing margin) as counts stays far inside int32_t: below
// 2^30 counts, checked as mm * counts_per_rev / lead_um (counts per um) <= 2^30 / 1000.
constexpr bool length_in_range(uint32_t mm, const ControllerConfig& c) {
  return mm * c.counts_per_rev / c.lead_um <= (static_cast<uint32_t>(1) << 30) / 1000u;
}

// True when every parameter is inside its own range (the list's).
constexpr bool each_in_range(const ControllerConfig& c) {
  return
#define AUTOSEAL_CONFIG_CHECK(type, name, value, lo, hi, meaning) \
  within(static_cast<int32_t>(c.name), lo, hi) &&
      AUTOSEAL_CONTROLLER_PARAMS(AUTOSEAL_CONFIG_CHECK)
#undef AUTOSEAL_CONFIG_CHECK
      true;
}

constexpr uint16_t larger(uint16_t a, uint16_t b) { return a > b ? a : b; }
constexpr uint16_t smaller(uint16_t a, uint16_t b) { return a < b ? a : b; }

// For parameters each inside its range: the settings that the firmware converts together keep
// its fixed point defined. counts_per_step 1..65535; every mm/s speed (travel, jog before
// homing, both homing speeds) at least 1 and at most kMaxSpeedQ8 as Q8 counts per tick for
// this geometry (checked for the slowest and the fastest); the longer travel plus the homing
// margin below 2^30 counts. (lead_um >= 100 there, so the divisions are defined.)
constexpr bool consistent(const ControllerConfig& c) {
  return counts_per_step_wide(c) >= 1 && counts_per_step_wide(c) <= 65535 &&
         speed_q8_of_mm_s(smaller(smaller(c.travel_speed_mm_s, c.jog_unhomed_mm_s),
                                  smaller(c.homing_seek_mm_s, c.homing_feed_mm_s)), c) >= 1 &&
         speed_q8_of_mm_s(larger(larger(c.travel_speed_mm_s, c.jog_unhomed_mm_s),
                                 larger(c.homing_seek_mm_s, c.homing_feed_mm_s)), c) <= kMaxSpeedQ8 &&
         length_in_range(static_cast<uint32_t>(larger(c.travel_x_mm, c.travel_y_mm)) +
                             c.homing_margin_mm, c);
}

// The whole set: every parameter inside its range, then consistent(). The firmware checks a
// value's own range where it enters (put_setting) and consistent() for the set it makes.
constexpr bool in_range(const ControllerConfig& c) { return each_in_range(c) && consistent(c); }

static_assert(in_range(ControllerConfig{}), "every default inside its range");

// The settings' count: their wire ids are 0 .. kSettingsCount - 1, in the list's order.
#define AUTOSEAL_CONFIG_COUNT(type, name, value, lo, hi, meaning) +1
constexpr uint8_t kSettingsCount = 0 AUTOSEAL_CONTROLLER_PARAMS(AUTOSEAL_CONFIG_COUNT);
#undef AUTOSEAL_CONFIG_COUNT

// The settings' wire ids by name (SettingId::travel_x_mm): the position in the list.
enum class SettingId : uint8_t {
#define AUTOSEAL_CONFIG_ID(type, name, value, lo, hi, meaning) name,
  AUTOSEAL_CONTROLLER_PARAMS(AUTOSEAL_CONFIG_ID)
#undef AUTOSEAL_CONFIG_ID
};

// Setting `id` of `c` as the wire's int32 (SETTING, the EEPROM image). False for an unknown id.
bool get_setting(const ControllerConfig& c, uint8_t id, int32_t* value);
// Stores `value` into setting `id` of `c` when it is inside that setting's range (the list's).
// False, `c` unchanged, for an unknown id or a value outside; consistent() is the caller's.
bool put_setting(ControllerConfig* c, uint8_t id, int32_t value);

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
