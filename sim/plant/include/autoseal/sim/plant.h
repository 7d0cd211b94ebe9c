// Physical model of the robot's two axes for the simulator and the hardware-in-the-loop rig: per
// axis a brushed 12 V DC gearmotor behind an H-bridge (armature resistance and inductance, back
// EMF, Coulomb + viscous + static friction), an x4 quadrature encoder on the output shaft, a
// ball screw and the carriage's inertia. Independent of the firmware core: it sees PWM and
// direction in, encoder counts out (the simavr rig turns counts into A/B edges itself, with the
// sequence of firmware/boards/mega2560/pins.h).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace autoseal::sim {

enum class Axis : uint8_t { kX = 0, kY = 1 };

// Every parameter of the model, defaults from the domain note. Motor figures are at the gearbox
// output shaft; the rotor inertia is reflected through gear_ratio.
struct MotorParams {
  double supply_v = 12.0;
  double driver_drop_v = 0.0;       // H-bridge drop at full drive (an L298 loses ~2 V)
  double no_load_rpm = 330.0;       // output shaft, at supply_v
  double no_load_current_a = 0.25;  // sets the friction torque
  double stall_current_a = 5.0;     // sets the armature resistance: supply_v / stall_current_a
  double inductance_h = 1.5e-3;
  double gear_ratio = 34.0;
  double rotor_inertia_kgm2 = 1.0e-6;
  double viscous_share = 0.3;       // part of the no-load friction that is viscous
  double static_friction_factor = 1.3;  // breakaway torque / Coulomb torque
  int pwm_max = 255;                // drive command full scale
};

struct AxisParams {
  int counts_per_rev = 1920;        // after x4 decoding
  double lead_mm = 5.0;
  double carriage_kg = 2.0;
  double screw_inertia_kgm2 = 2.0e-6;
  double start_mm = 0.0;
};

struct PlantParams {
  MotorParams motor;
  AxisParams x;
  AxisParams y;
  double substep_s = 5.0e-5;        // integration step
};

enum class ParamResult : uint8_t { kSet, kUnknown, kOutOfRange };
// A parameter's valid values: min..max inclusive, whole numbers only when `integer`.
struct ParamRange {
  double min;
  double max;
  bool integer;
};

// Sets one parameter by its config-file name (e.g. "motor.no_load_rpm", "x.carriage_kg"), if
// the value is inside the parameter's range (plant_param_range).
ParamResult set_plant_param(PlantParams& params, std::string_view name, double value);
std::optional<ParamRange> plant_param_range(std::string_view name);
std::vector<std::string> plant_param_names();

// Derived motor constants.
struct MotorConstants {
  double resistance_ohm;
  double back_emf_v_s_per_rad;  // = torque constant, N m / A
  double coulomb_nm;
  double viscous_nm_s_per_rad;
  double no_load_rad_s;
};
MotorConstants motor_constants(const MotorParams& motor);

// Carriage speed at full drive with no load, mm/s (the physical bound of the benchmark).
double no_load_speed_mm_s(const PlantParams& params, Axis axis);

class Plant {
 public:
  explicit Plant(const PlantParams& params);

  // Signed drive, -pwm_max..pwm_max; sign = direction, 0 = bridge disabled (the motor coasts).
  void set_drive(Axis axis, int pwm);
  // A jammed axis cannot turn (a crash, a seized screw): for stall tests.
  void set_jammed(Axis axis, bool jammed);
  void advance(double seconds);

  int32_t encoder_count(Axis axis) const;
  double position_mm(Axis axis) const;
  double velocity_mm_s(Axis axis) const;
  double current_a(Axis axis) const;
  double time_s() const { return time_s_; }
  const PlantParams& params() const { return params_; }

 private:
  struct AxisState {
    AxisParams params;
    double inertia = 0;
    double theta = 0;  // output shaft angle, rad
    double omega = 0;
    double current = 0;
    int pwm = 0;
    bool jammed = false;
  };
  void step(AxisState& axis, double dt) const;
  AxisState& state(Axis axis) { return axes_[static_cast<int>(axis)]; }
  const AxisState& state(Axis axis) const { return axes_[static_cast<int>(axis)]; }

  PlantParams params_;
  MotorConstants motor_;
  AxisState axes_[2];
  double time_s_ = 0;
};

}  // namespace autoseal::sim
