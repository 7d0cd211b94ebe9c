#include "autoseal/sim/plant.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace autoseal::sim {

namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;


template <typename T>
bool set_int(T& field, double value) {
  if (value != std::floor(value) || value <= 0) return false;
  field = static_cast<T>(value);
  return true;
}

}  // namespace

bool set_plant_param(PlantParams& p, std::string_view name, double value) {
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
  return {"substep_s", "motor.supply_v", "motor.driver_drop_v", "motor.no_load_rpm",
          "motor.no_load_current_a", "motor.stall_current_a", "motor.inductance_h",
          "motor.gear_ratio", "motor.rotor_inertia_kgm2", "motor.viscous_share",
          "motor.static_friction_factor", "motor.pwm_max", "x.counts_per_rev", "x.lead_mm",
          "x.carriage_kg", "x.screw_inertia_kgm2", "x.start_mm", "y.counts_per_rev", "y.lead_mm",
          "y.carriage_kg", "y.screw_inertia_kgm2", "y.start_mm"};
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
  const MotorParams& m = params.motor;
  for (int i = 0; i < 2; ++i) {
    AxisState& s = axes_[i];
    s.params = i == 0 ? params.x : params.y;
    const double screw = s.params.lead_mm / 1000.0 / kTwoPi;  // m per rad
    s.inertia = m.rotor_inertia_kgm2 * m.gear_ratio * m.gear_ratio +
                s.params.screw_inertia_kgm2 + s.params.carriage_kg * screw * screw;
    s.theta = s.params.start_mm / s.params.lead_mm * kTwoPi;
  }
}

void Plant::set_drive(Axis axis, int pwm) {
  state(axis).pwm = std::clamp(pwm, -params_.motor.pwm_max, params_.motor.pwm_max);
}

void Plant::set_jammed(Axis axis, bool jammed) {
  state(axis).jammed = jammed;
  if (jammed) state(axis).omega = 0;
}

void Plant::advance(double seconds) {
  const int steps = std::max(1, static_cast<int>(std::lround(seconds / params_.substep_s)));
  const double dt = seconds / steps;
  for (int i = 0; i < steps; ++i) {
    step(axes_[0], dt);
    step(axes_[1], dt);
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
}

int32_t Plant::encoder_count(Axis axis) const {
  const AxisState& s = state(axis);
  return static_cast<int32_t>(std::floor(s.theta / kTwoPi * s.params.counts_per_rev));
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
