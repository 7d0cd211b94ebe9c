// The machine frame as sealsend sees it: millimetres from machine zero, the controller's encoder
// counts and lattice steps (HELLO's counts_per_step and step_um), the travel, a job's start
// rounded to the lattice, the first code of a path that leaves the travel, and the coordinates a
// user types ("X,Y" in options, plain numbers elsewhere), each checked where it enters.
#ifndef AUTOSEAL_SENDER_MACHINE_FRAME_H
#define AUTOSEAL_SENDER_MACHINE_FRAME_H

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>

#include "autoseal/direction_code.h"
#include "autoseal/messages.h"

namespace autoseal::sender {

struct MachineMm {
  double x = 0.0;
  double y = 0.0;
};

// A lattice point, steps from machine zero on each axis.
struct LatticePoint {
  int32_t x = 0;
  int32_t y = 0;
  friend bool operator==(const LatticePoint&, const LatticePoint&) = default;
};

// The geometry and travel of one controller: from its HELLO, or the parameter list's defaults
// (for --dry-run, before any controller is known).
struct MachineGeometry {
  uint16_t counts_per_step = 480;
  uint16_t step_um = 1250;
  uint16_t travel_x_mm = 500;
  uint16_t travel_y_mm = 400;

  static MachineGeometry of(const HelloMsg& hello);
  static MachineGeometry defaults();  // AUTOSEAL_CONTROLLER_PARAMS' defaults

  double step_mm() const { return step_um / 1000.0; }
  double mm_of_counts(int64_t counts) const;
  // Rounded to the nearest count; nullopt beyond int32.
  std::optional<int32_t> counts_of_mm(double mm) const;
  double mm_of_steps(int64_t steps) const { return static_cast<double>(steps) * step_mm(); }
  // The last lattice point inside the travel on each axis: floor(travel / step).
  int32_t max_x_steps() const;
  int32_t max_y_steps() const;
  bool inside_mm(MachineMm p) const;  // within [0, travel] on both axes
  bool inside_steps(LatticePoint p) const;
  // "0..500 x 0..400 mm"
  std::string travel_text() const;
};

// A requested start rounded to the lattice from machine zero, and whether that moved it.
struct LatticeStart {
  LatticePoint steps;
  MachineMm mm;        // the lattice point in mm
  MachineMm requested;
  bool moved = false;  // more than a micrometre from the request
};
LatticeStart round_to_lattice(const MachineGeometry& geometry, MachineMm requested);

// The first point of a job (its start, or a code's target) outside the travel.
struct TravelExit {
  bool at_start = false;  // the start itself is outside
  uint32_t index = 0;     // else the code whose target leaves the travel
  LatticePoint target;
  MachineMm target_mm;
};
// Walks codes[first_index..] from `start`; nullopt when every point is inside the travel.
std::optional<TravelExit> first_exit_from_travel(const MachineGeometry& geometry,
                                                 std::span<const DirectionCode> codes,
                                                 uint32_t first_index, LatticePoint start);
// Where code `index` starts (and code index - 1 ends) when the job starts at `start` with code
// `from`: start plus the steps of codes [from, index).
LatticePoint position_before(std::span<const DirectionCode> codes, uint32_t from, uint32_t index,
                             LatticePoint start);

// One coordinate in mm ("12.5", "-3"): a finite number and nothing else; nullopt otherwise.
std::optional<double> parse_mm(std::string_view text);
// "X,Y" in mm (an option's form); `error` says what is wrong.
std::optional<MachineMm> parse_point_option(std::string_view text, std::string* error);

// "(12.500, 40.000) mm"
std::string mm_text(MachineMm p);

}  // namespace autoseal::sender

#endif  // AUTOSEAL_SENDER_MACHINE_FRAME_H
