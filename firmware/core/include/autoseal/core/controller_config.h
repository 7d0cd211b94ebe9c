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

// The settings' count: their wire ids are 0 .. kSettingsCount - 1, in the list's order.
#define AUTOSEAL_CONFIG_COUNT(type, name, value, lo, hi, meaning) +1
constexpr uint8_t kSettingsCount = 0 AUTOSEAL_CONTROLLER_PARAMS(AUTOSEAL_CONFIG_COUNT);
#undef AUTOSEAL_CONFIG_COUNT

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
