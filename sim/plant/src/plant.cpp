#include "autoseal/sim/plant.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <optional>
#include <sstream>
#include <stdexcept>

namespace autoseal::sim {

namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;


// One plant parameter: its config-file name, its range and how it is set. The ranges refuse
// what the model divides by (zero or negative), what no real drive has, and switch layouts that
// cannot work (a min switch at or above 0, a max switch inside the travel).
struct PlantParam {
  const char* name;
  double min;
  double max;
  bool integer;
  void (*set)(PlantParams&, double);
};

#define AUTOSEAL_PLANT(key, lo, hi) \
  {#key, lo, hi, false, [](PlantParams& p, double v) { p.key = v; }}
#define AUTOSEAL_MOTOR(key, lo, hi) \
  {"motor." #key, lo, hi, false, [](PlantParams& p, double v) { p.motor.key = v; }}
#define AUTOSEAL_AXIS(axis, key, lo, hi) \
  {#axis "." #key, lo, hi, false, [](PlantParams& p, double v) { p.axis.key = v; }}
#define AUTOSEAL_AXIS_FAULT(axis, key) \
  {#axis "." #key, 0, 3, true, \
   [](PlantParams& p, double v) { p.axis.key = static_cast<SwitchFault>(static_cast<uint8_t>(v)); }}
#define AUTOSEAL_SWITCH(key, lo, hi) \
  {"switch." #key, lo, hi, false, [](PlantParams& p, double v) { p.switches.key = v; }}
#define AUTOSEAL_DISPENSER(key, lo, hi) \
  {"dispenser." #key, lo, hi, false, [](PlantParams& p, double v) { p.dispenser.key = v; }}
#define AUTOSEAL_AXES(axis)                                                               \
  {#axis ".counts_per_rev", 1, 1e6, true,                                                \
   [](PlantParams& p, double v) { p.axis.counts_per_rev = static_cast<int>(v); }},       \
  AUTOSEAL_AXIS(axis, lead_mm, 0.1, 100),                                                 \
  AUTOSEAL_AXIS(axis, carriage_kg, 0, 1000),                                              \
  AUTOSEAL_AXIS(axis, screw_inertia_kgm2, 0, 1),                                          \
  AUTOSEAL_AXIS(axis, start_mm, -1e6, 1e6),                                               \
  AUTOSEAL_AXIS(axis, travel_mm, 1, 10000),                                               \
  AUTOSEAL_AXIS(axis, min_switch_mm, -50, -0.01),                                         \
  AUTOSEAL_AXIS(axis, max_switch_past_mm, 0.01, 50),                                      \
  AUTOSEAL_AXIS(axis, stop_past_switch_mm, 0.5, 50),                                      \
  AUTOSEAL_AXIS_FAULT(axis, min_switch_fault),                                            \
  AUTOSEAL_AXIS_FAULT(axis, max_switch_fault)

const PlantParam kPlantParams[] = {
    AUTOSEAL_PLANT(substep_s, 1e-7, 1e-3),
    AUTOSEAL_MOTOR(supply_v, 0.1, 1000),
    AUTOSEAL_MOTOR(driver_drop_v, 0, 100),
    AUTOSEAL_MOTOR(no_load_rpm, 0.1, 1e5),
    AUTOSEAL_MOTOR(no_load_current_a, 0, 100),
    AUTOSEAL_MOTOR(stall_current_a, 1e-3, 1000),
    AUTOSEAL_MOTOR(inductance_h, 1e-6, 10),
    AUTOSEAL_MOTOR(gear_ratio, 1e-2, 1e4),
    AUTOSEAL_MOTOR(rotor_inertia_kgm2, 1e-9, 1),
    AUTOSEAL_MOTOR(viscous_share, 0, 1),
    AUTOSEAL_MOTOR(static_friction_factor, 1, 10),
    {"motor.pwm_max", 1, 65535, true,
     [](PlantParams& p, double v) { p.motor.pwm_max = static_cast<int>(v); }},
    AUTOSEAL_AXES(x),
    AUTOSEAL_AXES(y),
    {"limits", 0, 1, true, [](PlantParams& p, double v) { p.limits = v != 0; }},
    {"seed", 0, 4294967295.0, true,
     [](PlantParams& p, double v) { p.seed = static_cast<uint64_t>(v); }},
    AUTOSEAL_SWITCH(hysteresis_mm, 0, 2),
    AUTOSEAL_SWITCH(bounce_ms, 0, 50),
    AUTOSEAL_SWITCH(repeatability_mm, 0, 0.1),
    AUTOSEAL_DISPENSER(flow_mm3_s, 0, 10000),
    AUTOSEAL_DISPENSER(open_dead_ms, 0, 1000),
    AUTOSEAL_DISPENSER(close_dead_ms, 0, 1000),
    AUTOSEAL_DISPENSER(lag_ms, 0, 1000),
};

#undef AUTOSEAL_AXES
#undef AUTOSEAL_SWITCH
#undef AUTOSEAL_DISPENSER
#undef AUTOSEAL_AXIS_FAULT
#undef AUTOSEAL_AXIS
#undef AUTOSEAL_MOTOR
#undef AUTOSEAL_PLANT

const PlantParam* find_plant_param(std::string_view name) {
  for (const PlantParam& param : kPlantParams) {
    if (name == param.name) return &param;
  }
  return nullptr;
}

}  // namespace

const char* switch_name(LimitSwitch s) {
  switch (s) {
    case LimitSwitch::kXMin: return "X-min";
    case LimitSwitch::kXMax: return "X-max";
    case LimitSwitch::kYMin: return "Y-min";
    case LimitSwitch::kYMax: return "Y-max";
  }
  return "?";
}

TravelLayout travel_layout(const AxisParams& a) {
  const double max_switch = a.travel_mm + a.max_switch_past_mm;
  return {a.min_switch_mm - a.stop_past_switch_mm, a.min_switch_mm, max_switch,
          max_switch + a.stop_past_switch_mm};
}

std::string plant_params_error(const PlantParams& p) {
  if (!p.limits) return {};
  for (const AxisParams* a : {&p.x, &p.y}) {
    const TravelLayout t = travel_layout(*a);
    if (!(a->start_mm >= t.min_stop_mm && a->start_mm <= t.max_stop_mm)) {
      std::ostringstream os;
      os.precision(15);
      os << (a == &p.x ? "x" : "y") << ".start_mm = " << a->start_mm
         << " lies outside the hard stops [" << t.min_stop_mm << ", " << t.max_stop_mm << "]";
      return os.str();
    }
  }
  return {};
}

ParamResult set_plant_param(PlantParams& p, std::string_view name, double value) {
  const PlantParam* param = find_plant_param(name);
  if (param == nullptr) return ParamResult::kUnknown;
  if (!(value >= param->min && value <= param->max) ||
      (param->integer && value != std::floor(value))) {
    return ParamResult::kOutOfRange;
  }
  param->set(p, value);
  return ParamResult::kSet;
}

std::optional<ParamRange> plant_param_range(std::string_view name) {
  const PlantParam* param = find_plant_param(name);
  if (param == nullptr) return std::nullopt;
  return ParamRange{param->min, param->max, param->integer};
}

std::vector<std::string> plant_param_names() {
  std::vector<std::string> names;
  for (const PlantParam& param : kPlantParams) names.emplace_back(param.name);
  return names;
}

MotorConstants motor_constants(const MotorParams& m) {
  MotorConstants c{};
  c.resistance_ohm = m.supply_v / m.stall_current_a;
  c.no_load_rad_s = m.no_load_rpm * kTwoPi / 60.0;
  c.back_emf_v_s_per_rad = (m.supply_v - c.resistance_ohm * m.no_load_current_a) / c.no_load_rad_s;
  const double friction_nm = c.back_emf_v_s_per_rad * m.no_load_current_a;
  c.coulomb_nm = friction_nm * (1.0 - m.viscous_share);
  c.viscous_nm_s_per_rad = friction_nm * m.viscous_share / c.no_load_rad_s;
  return c;
}

double no_load_speed_mm_s(const PlantParams& params, Axis axis) {
  const AxisParams& a = axis == Axis::kX ? params.x : params.y;
  const MotorConstants c = motor_constants(params.motor);
  // Full drive: the speed where back EMF + I R balances the supply with only friction as load.
  const double v = params.motor.supply_v - params.motor.driver_drop_v;
  const double k = c.back_emf_v_s_per_rad;
  const double r = c.resistance_ohm;
  const double omega = (v - r * c.coulomb_nm / k) / (k + r * c.viscous_nm_s_per_rad / k);
  return omega / kTwoPi * a.lead_mm;
}

Plant::Plant(const PlantParams& params) : params_(params), motor_(motor_constants(params.motor)) {
  if (const std::string error = plant_params_error(params); !error.empty()) {
    throw std::invalid_argument("plant: " + error);
  }
  const MotorParams& m = params.motor;
  SwitchNoise seeds(params.seed);
  for (int i = 0; i < 2; ++i) {
    AxisState& s = axes_[i];
    s.params = i == 0 ? params.x : params.y;
    const double screw = s.params.lead_mm / 1000.0 / kTwoPi;  // m per rad
    s.inertia = m.rotor_inertia_kgm2 * m.gear_ratio * m.gear_ratio +
                s.params.screw_inertia_kgm2 + s.params.carriage_kg * screw * screw;
    const double rad_per_mm = kTwoPi / s.params.lead_mm;
    s.theta = s.params.start_mm * rad_per_mm;
    s.power_up_count = static_cast<int64_t>(std::floor(s.theta / kTwoPi * s.params.counts_per_rev));
    const TravelLayout t = travel_layout(s.params);
    constexpr double kUnbounded = std::numeric_limits<double>::infinity();
    s.min_theta = params.limits ? t.min_stop_mm * rad_per_mm : -kUnbounded;
    s.max_theta = params.limits ? t.max_stop_mm * rad_per_mm : kUnbounded;
    switches_[2 * i] = SwitchContact(SwitchContact::Side::kMin, t.min_switch_mm, params.limits,
                                     params.switches, s.params.min_switch_fault, seeds.next(),
                                     s.params.start_mm);
    switches_[2 * i + 1] = SwitchContact(SwitchContact::Side::kMax, t.max_switch_mm, params.limits,
                                         params.switches, s.params.max_switch_fault, seeds.next(),
                                         s.params.start_mm);
  }
}

void Plant::set_drive(Axis axis, int pwm) {
  state(axis).pwm = std::clamp(pwm, -params_.motor.pwm_max, params_.motor.pwm_max);
}

void Plant::set_jammed(Axis axis, bool jammed) {
  state(axis).jammed = jammed;
  if (jammed) state(axis).omega = 0;
}

void Plant::set_switch_fault(LimitSwitch s, SwitchFault fault) {
  switches_[static_cast<int>(s)].set_fault(fault, time_s_);
}

void Plant::advance(double seconds) {
  const int steps = std::max(1, static_cast<int>(std::lround(seconds / params_.substep_s)));
  const double dt = seconds / steps;
  for (int i = 0; i < steps; ++i) {
    step(axes_[0], dt);
    step(axes_[1], dt);
    const double t = time_s_ + dt * (i + 1);
    for (int sw = 0; sw < kLimitSwitchCount; ++sw) {
      switches_[sw].update(position_mm(axis_of(static_cast<LimitSwitch>(sw))), t);
    }
  }
  time_s_ += seconds;
}

void Plant::step(AxisState& s, double dt) const {
  const MotorParams& m = params_.motor;
  const double k = motor_.back_emf_v_s_per_rad;
  const double r = motor_.resistance_ohm;
  if (s.pwm == 0) {
    s.current = 0;  // bridge disabled: no path for the back EMF below the supply, the motor coasts
  } else {
    const double volts = (m.supply_v - m.driver_drop_v) * s.pwm / m.pwm_max;
    // Semi-implicit in the current: stable for any dt against the L/R time constant.
    s.current = (s.current + dt / m.inductance_h * (volts - k * s.omega)) /
                (1.0 + dt * r / m.inductance_h);
  }
  if (s.jammed) {
    s.omega = 0;
    return;
  }
  const double torque = k * s.current;
  const double coulomb = motor_.coulomb_nm;
  if (s.omega == 0.0) {
    if (std::abs(torque) <= coulomb * m.static_friction_factor) return;  // stuck
    s.omega = (torque - std::copysign(coulomb, torque)) / s.inertia * dt;
  } else {
    const double friction = std::copysign(coulomb, s.omega) + motor_.viscous_nm_s_per_rad * s.omega;
    const double next = s.omega + (torque - friction) / s.inertia * dt;
    // Friction brings the shaft to rest; it cannot reverse it.
    s.omega = (next * s.omega < 0 && std::abs(torque) <= coulomb * m.static_friction_factor)
                  ? 0.0
                  : next;
  }
  s.theta += s.omega * dt;
  if (s.theta < s.min_theta || s.theta > s.max_theta) {  // into a hard stop: it stops dead
    s.theta = std::clamp(s.theta, s.min_theta, s.max_theta);
    s.omega = 0;
  }
}

int32_t Plant::encoder_count(Axis axis) const {
  const AxisState& s = state(axis);
  const auto absolute = static_cast<int64_t>(std::floor(s.theta / kTwoPi * s.params.counts_per_rev));
  return static_cast<int32_t>(absolute - s.power_up_count);
}

double Plant::position_mm(Axis axis) const {
  const AxisState& s = state(axis);
  return s.theta / kTwoPi * s.params.lead_mm;
}

double Plant::velocity_mm_s(Axis axis) const {
  const AxisState& s = state(axis);
  return s.omega / kTwoPi * s.params.lead_mm;
}

double Plant::current_a(Axis axis) const { return state(axis).current; }

}  // namespace autoseal::sim
