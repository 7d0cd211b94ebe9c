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


template <typename T>
bool set_int(T& field, double value) {
  if (value != std::floor(value) || value <= 0) return false;
  field = static_cast<T>(value);
  return true;
}

// A travel, switch or seed parameter's valid values.
struct Range {
  double lo;
  double hi;
  bool lo_open;
  bool hi_open;
  bool integer;

  bool holds(double v) const {
    if (!(lo_open ? v > lo : v >= lo) || !(hi_open ? v < hi : v <= hi)) return false;
    return !integer || v == std::floor(v);
  }
  std::string text() const {
    std::ostringstream os;
    os.precision(15);
    os << (lo_open ? '(' : '[') << lo << ", " << hi << (hi_open ? ')' : ']');
    if (integer) os << ", an integer";
    return os.str();
  }
};

SwitchFault to_fault(double v) { return static_cast<SwitchFault>(static_cast<uint8_t>(v)); }

struct PlantWideParam {
  const char* name;
  Range range;
  void (*set)(PlantParams&, double);
};
const PlantWideParam kPlantWideParams[] = {
    {"limits", {0, 1, false, false, true}, [](PlantParams& p, double v) { p.limits = v != 0; }},
    {"seed", {0, 4294967295.0, false, false, true},
     [](PlantParams& p, double v) { p.seed = static_cast<uint64_t>(v); }},
    {"switch.hysteresis_mm", {0, 2, false, false, false},
     [](PlantParams& p, double v) { p.switches.hysteresis_mm = v; }},
    {"switch.bounce_ms", {0, 50, false, false, false},
     [](PlantParams& p, double v) { p.switches.bounce_ms = v; }},
    {"switch.repeatability_mm", {0, 0.1, false, false, false},
     [](PlantParams& p, double v) { p.switches.repeatability_mm = v; }},
};

// Per axis, after "x." or "y.".
struct AxisTravelParam {
  const char* key;
  Range range;
  void (*set)(AxisParams&, double);
};
const AxisTravelParam kAxisTravelParams[] = {
    {"travel_mm", {0, 10000, true, false, false},
     [](AxisParams& a, double v) { a.travel_mm = v; }},
    {"min_switch_mm", {-50, 0, false, true, false},
     [](AxisParams& a, double v) { a.min_switch_mm = v; }},
    {"max_switch_past_mm", {0, 50, true, false, false},
     [](AxisParams& a, double v) { a.max_switch_past_mm = v; }},
    {"stop_past_switch_mm", {0.5, 50, false, false, false},
     [](AxisParams& a, double v) { a.stop_past_switch_mm = v; }},
    {"min_switch_fault", {0, 3, false, false, true},
     [](AxisParams& a, double v) { a.min_switch_fault = to_fault(v); }},
    {"max_switch_fault", {0, 3, false, false, true},
     [](AxisParams& a, double v) { a.max_switch_fault = to_fault(v); }},
};

struct TravelParamHit {
  Range range;
  void (*set_plant)(PlantParams&, double) = nullptr;
  void (*set_axis)(AxisParams&, double) = nullptr;
  AxisParams PlantParams::*axis = nullptr;
};

std::optional<TravelParamHit> find_travel_param(std::string_view name) {
  for (const PlantWideParam& w : kPlantWideParams) {
    if (name == w.name) return TravelParamHit{w.range, w.set, nullptr, nullptr};
  }
  for (AxisParams PlantParams::*axis : {&PlantParams::x, &PlantParams::y}) {
    const std::string_view prefix = axis == &PlantParams::x ? "x." : "y.";
    if (!name.starts_with(prefix)) continue;
    for (const AxisTravelParam& a : kAxisTravelParams) {
      if (name.substr(2) == a.key) return TravelParamHit{a.range, nullptr, a.set, axis};
    }
  }
  return std::nullopt;
}

// The travel, switch and seed parameters: nullopt for any other name.
std::optional<bool> set_travel_param(PlantParams& p, std::string_view name, double value) {
  const std::optional<TravelParamHit> hit = find_travel_param(name);
  if (!hit) return std::nullopt;
  if (!hit->range.holds(value)) return false;
  if (hit->set_plant != nullptr) {
    hit->set_plant(p, value);
  } else {
    hit->set_axis(p.*(hit->axis), value);
  }
  return true;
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

std::string plant_param_range(std::string_view name) {
  const std::optional<TravelParamHit> hit = find_travel_param(name);
  return hit ? hit->range.text() : std::string{};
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

bool set_plant_param(PlantParams& p, std::string_view name, double value) {
  if (const std::optional<bool> travel = set_travel_param(p, name, value)) return *travel;
  struct Motor { const char* key; double MotorParams::*field; };
  static const Motor motor_fields[] = {
      {"supply_v", &MotorParams::supply_v},
      {"driver_drop_v", &MotorParams::driver_drop_v},
      {"no_load_rpm", &MotorParams::no_load_rpm},
      {"no_load_current_a", &MotorParams::no_load_current_a},
      {"stall_current_a", &MotorParams::stall_current_a},
      {"inductance_h", &MotorParams::inductance_h},
      {"gear_ratio", &MotorParams::gear_ratio},
      {"rotor_inertia_kgm2", &MotorParams::rotor_inertia_kgm2},
      {"viscous_share", &MotorParams::viscous_share},
      {"static_friction_factor", &MotorParams::static_friction_factor},
  };
  struct AxisField { const char* key; double AxisParams::*field; };
  static const AxisField axis_fields[] = {
      {"lead_mm", &AxisParams::lead_mm},
      {"carriage_kg", &AxisParams::carriage_kg},
      {"screw_inertia_kgm2", &AxisParams::screw_inertia_kgm2},
      {"start_mm", &AxisParams::start_mm},
  };
  if (name == "substep_s") {
    if (!(value > 0 && value <= 1e-3)) return false;
    p.substep_s = value;
    return true;
  }
  if (name == "motor.pwm_max") return set_int(p.motor.pwm_max, value);
  if (name.starts_with("motor.")) {
    const std::string_view key = name.substr(6);
    for (const Motor& m : motor_fields) {
      if (key == m.key) {
        p.motor.*m.field = value;
        return true;
      }
    }
    return false;
  }
  for (AxisParams* axis : {&p.x, &p.y}) {
    const std::string_view prefix = axis == &p.x ? "x." : "y.";
    if (!name.starts_with(prefix)) continue;
    const std::string_view key = name.substr(2);
    if (key == "counts_per_rev") return set_int(axis->counts_per_rev, value);
    for (const AxisField& a : axis_fields) {
      if (key == a.key) {
        axis->*a.field = value;
        return true;
      }
    }
    return false;
  }
  return false;
}

std::vector<std::string> plant_param_names() {
  std::vector<std::string> names = {"substep_s", "motor.supply_v", "motor.driver_drop_v", "motor.no_load_rpm",
          "motor.no_load_current_a", "motor.stall_current_a", "motor.inductance_h",
          "motor.gear_ratio", "motor.rotor_inertia_kgm2", "motor.viscous_share",
          "motor.static_friction_factor", "motor.pwm_max", "x.counts_per_rev", "x.lead_mm",
          "x.carriage_kg", "x.screw_inertia_kgm2", "x.start_mm", "y.counts_per_rev", "y.lead_mm",
          "y.carriage_kg", "y.screw_inertia_kgm2", "y.start_mm"};
  for (const PlantWideParam& w : kPlantWideParams) names.emplace_back(w.name);
  for (const char* axis : {"x.", "y."}) {
    for (const AxisTravelParam& a : kAxisTravelParams) names.push_back(std::string(axis) + a.key);
  }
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

uint8_t Plant::quadrature(Axis axis) const {
  static constexpr uint8_t kGray[4] = {0b00, 0b01, 0b11, 0b10};
  const int32_t count = encoder_count(axis);
  return kGray[static_cast<uint32_t>(count) & 3u];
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
