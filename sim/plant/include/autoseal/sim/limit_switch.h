// One normally closed limit switch of the plant (sim/plant): its trip point with a little noise
// drawn per approach, hysteresis, contact bounce from a seeded generator, and injected wiring
// faults, as its input pin reads them. Knows positions in table mm, not axes or the firmware.
#pragma once

#include <cstdint>

namespace autoseal::sim {

// What is wrong with a switch or its wire (config value in brackets).
enum class SwitchFault : uint8_t {
  kNone = 0,           // works (0)
  kNeverTriggers = 1,  // the carriage passes it without opening the contact: reads not pressed (1)
  kStuckPressed = 2,   // the contact stays open: reads pressed (2)
  kBrokenWire = 3,     // the pull-up has nothing to pull against: reads pressed (3)
};

// Behaviour shared by the four switches.
struct SwitchParams {
  double hysteresis_mm = 0.3;       // releases this far back from where it tripped
  double bounce_ms = 3.0;           // the contact chatters this long after every change
  double repeatability_mm = 0.004;  // trip point uniform within +-this, drawn per approach
};

// splitmix64: small, fast and the same on every platform, so a seed reproduces a run.
class SwitchNoise {
 public:
  explicit SwitchNoise(uint64_t seed = 0) : state_(seed) {}
  uint64_t next();
  double uniform();  // [0, 1)

 private:
  uint64_t state_;
};

class SwitchContact {
 public:
  // Which way the carriage moves to press it: a min switch trips at or below its trip point.
  enum class Side : uint8_t { kMin, kMax };

  SwitchContact() = default;
  // `fitted` false: no switch on the axis; the contact stays closed (only a fault changes that).
  // The state at `position_mm` is the power-up state, without bounce.
  SwitchContact(Side side, double trip_mm, bool fitted, const SwitchParams& params,
                SwitchFault fault, uint64_t seed, double position_mm);

  // Called after every integration substep with the carriage position and the plant's time.
  void update(double position_mm, double time_s);
  void set_fault(SwitchFault fault, double time_s);

  // The carriage holds the switch pressed: geometry, hysteresis and noise; no bounce, no fault.
  bool pressed() const { return pressed_; }
  // The input pin: true = HIGH = contact open (pressed, stuck or broken wire), bounce included.
  bool input_high() const { return level_; }
  SwitchFault fault() const { return fault_; }

 private:
  bool settled_level() const;
  void follow_settled(double time_s);
  double next_toggle_gap_s();

  Side side_ = Side::kMin;
  double trip_mm_ = 0;       // nominal trip point
  double approach_mm_ = 0;   // trip point of this approach: nominal + noise
  bool fitted_ = false;
  SwitchParams params_;
  SwitchFault fault_ = SwitchFault::kNone;
  SwitchNoise noise_;
  bool pressed_ = false;
  bool level_ = false;       // pin level as read
  bool target_level_ = false;  // the level the bounce settles to
  bool bouncing_ = false;
  double bounce_end_s_ = 0;
  double next_toggle_s_ = 0;
};

}  // namespace autoseal::sim
