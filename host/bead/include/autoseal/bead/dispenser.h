// The dispenser behind the valve, as a plant: while the valve is commanded open the material
// flows at flow_mm3_s, but only open_dead_ms after the command opens it and until close_dead_ms
// after the command closes it (the dispenser's dead times), and the flow follows that delayed
// valve through a first-order lag of lag_ms (the material's compliance). What leaves the nozzle
// each step is the volume the bead gets at the carriage's position then.
#pragma once

#include <cstdint>
#include <deque>

namespace autoseal::bead {

// Defaults: the reference dispenser. sealsim's config file sets them as plant parameters
// (dispenser.flow_mm3_s, ...), range-checked there with every other plant parameter.
struct DispenserParams {
  double flow_mm3_s = 20.0;    // while open and settled: a 1.1 mm bead at about 21 mm/s
  double open_dead_ms = 30.0;  // command open -> material starts
  double close_dead_ms = 20.0;  // command closed -> material stops
  double lag_ms = 15.0;        // first-order time constant of the flow after the dead time
};

class Dispenser {
 public:
  explicit Dispenser(const DispenserParams& params) : p_(params) {}

  // `dt_ms` of time with the valve commanded `open` (the command held for the whole step):
  // the volume that left the nozzle meanwhile, mm^3.
  double step(bool open, double dt_ms);
  double flow_mm3_s() const { return flow_; }
  // Material is flowing or will (a delayed change still pending, or the lag not settled).
  bool active() const;
  const DispenserParams& params() const { return p_; }

 private:
  struct Change {
    double at_ms;  // when it reaches the material
    bool open;
  };
  DispenserParams p_;
  double now_ms_ = 0;
  bool commanded_ = false;
  bool material_open_ = false;  // the valve as the material sees it, after the dead time
  std::deque<Change> pending_;
  double flow_ = 0;
};

}  // namespace autoseal::bead
