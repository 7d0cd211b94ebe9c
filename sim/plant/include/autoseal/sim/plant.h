// Physical model of the robot's two axes for the simulator and the hardware-in-the-loop rig: per
// axis a brushed 12 V DC gearmotor behind an H-bridge (armature resistance and inductance, back
// EMF, Coulomb + viscous + static friction), an x4 quadrature encoder on the output shaft, a
// ball screw and the carriage's inertia. Independent of the firmware core: it sees PWM and
// direction in, encoder counts out (the simavr rig turns counts into A/B edges itself, with the
// sequence of firmware/boards/mega2560/pins.h).
//
// Coordinates: each axis's carriage position is in "table mm", 0 at the start of the travel and
// positive along it, so the travel is [0, travel_mm]: with the default switch layout that is the
// machine frame of docs/architecture.md (the min switch trips at -2 mm and homing pulls off 2 mm
// beyond it, to 0). Only tests and the simulator's own traces see table mm: the firmware sees
// encoder counts, which are incremental (0 at power-up, wherever the carriage is), and the four
// limit switches' input pins.
//
// Travel (PlantParams::limits): off by default, so the axes run unbounded and the switches read
// closed, as every job that starts wherever the carriage stands needs (the 1016-code benchmark
// contour spans 437.5 x 450 mm, more than the 400 mm Y travel). On, each axis has, from below: a
// hard stop stop_past_switch_mm below the min switch, the min switch tripping at min_switch_mm (below 0), the travel, the max
// switch tripping max_switch_past_mm beyond travel_mm, and a hard stop stop_past_switch_mm beyond
// that. A carriage driven into a stop stays there (rigid, inelastic: it stops dead, the encoder
// stops changing and the motor draws its stall current).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "autoseal/bead/dispenser.h"
#include "autoseal/sim/limit_switch.h"

namespace autoseal::sim {

enum class Axis : uint8_t { kX = 0, kY = 1 };

// The four limit switches, normally closed to ground: the min switches are also the home switches.
enum class LimitSwitch : uint8_t { kXMin = 0, kXMax = 1, kYMin = 2, kYMax = 3 };
inline constexpr int kLimitSwitchCount = 4;
constexpr Axis axis_of(LimitSwitch s) { return static_cast<uint8_t>(s) < 2 ? Axis::kX : Axis::kY; }
constexpr bool is_min_switch(LimitSwitch s) { return (static_cast<uint8_t>(s) & 1u) == 0; }
// "X-min", "X-max", "Y-min", "Y-max".
const char* switch_name(LimitSwitch s);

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
  double start_mm = 0.0;             // power-up position, table mm (the encoder then reads 0)
  // Travel and switch layout, table mm; they act only with PlantParams::limits on.
  double travel_mm = 500.0;
  double min_switch_mm = -2.0;        // min switch trip point, below 0
  double max_switch_past_mm = 2.0;    // max switch trips this far beyond travel_mm
  double stop_past_switch_mm = 6.0;   // each hard stop this far beyond its switch's trip point
  SwitchFault min_switch_fault = SwitchFault::kNone;
  SwitchFault max_switch_fault = SwitchFault::kNone;
};

struct PlantParams {
  MotorParams motor;
  AxisParams x;
  AxisParams y{.travel_mm = 400.0};
  double substep_s = 5.0e-5;        // integration step
  bool limits = false;              // travel, hard stops and switches on (see the opening comment)
  SwitchParams switches;
  uint64_t seed = 1;                // the switches' trip noise and bounce
  bead::DispenserParams dispenser;  // the material behind the valve (sealsim's bead model)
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

// Where the ends of one axis are, table mm (nominal trip points, without the per-approach noise).
struct TravelLayout {
  double min_stop_mm;
  double min_switch_mm;
  double max_switch_mm;
  double max_stop_mm;
};
TravelLayout travel_layout(const AxisParams& axis);

// What is inconsistent across parameters (a power-up position outside the hard stops), naming the
// parameter, its value and the range; empty when the set is usable. Plant's constructor throws
// std::invalid_argument with this text.
std::string plant_params_error(const PlantParams& params);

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
  // Injects a fault into a running plant (PlantParams sets one from power-up).
  void set_switch_fault(LimitSwitch s, SwitchFault fault);
  void advance(double seconds);

  // Counts since power-up.
  int32_t encoder_count(Axis axis) const;
  double position_mm(Axis axis) const;  // table mm
  double velocity_mm_s(Axis axis) const;
  double current_a(Axis axis) const;
  double time_s() const { return time_s_; }
  // The switch's input pin, bounce and faults included: true = HIGH = pressed or wire broken.
  bool limit_input(LimitSwitch s) const { return switches_[static_cast<int>(s)].input_high(); }
  // Whether the carriage holds the switch pressed (no bounce, no fault): for tests.
  bool switch_pressed_truth(LimitSwitch s) const {
    return switches_[static_cast<int>(s)].pressed();
  }
  const PlantParams& params() const { return params_; }

 private:
  struct AxisState {
    AxisParams params;
    double inertia = 0;
    double theta = 0;  // output shaft angle, rad; 0 at table 0
    double min_theta = 0;  // the hard stops (limits on), else unbounded
    double max_theta = 0;
    int64_t power_up_count = 0;  // the absolute count the incremental encoder started from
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
  SwitchContact switches_[kLimitSwitchCount];
  double time_s_ = 0;
};

}  // namespace autoseal::sim
