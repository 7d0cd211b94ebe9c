// sealsim's simulated table: the plant's travel, hard stops and four switches on (by default),
// the plant's travel made the controller's travel setting, the power-up position (--power-up) and
// the switch faults (--switch-fault), each range-checked with a message naming the option, the
// value and what it accepts. Also the machine frame in the plant's table mm, for the traces, the
// plot and the stats. It drives nothing.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "autoseal/sim/plant.h"
#include "autoseal/sim/sim_config.h"

namespace autoseal::sim {

struct TablePoint {
  double x_mm;
  double y_mm;
};

// "X,Y": two finite numbers, mm. Throws std::runtime_error naming `option` and the text.
TablePoint parse_xy(std::string_view text, std::string_view option);

// --switch-fault SWITCH=KIND[@S]: SWITCH X-min, X-max, Y-min or Y-max; KIND never (never
// triggers), stuck (stuck pressed), broken (broken wire: reads pressed) or none; @S: from S
// seconds of simulated time on, else from power-up.
struct SwitchFaultOption {
  LimitSwitch which;
  SwitchFault fault;
  std::optional<double> at_s;
};
SwitchFaultOption parse_switch_fault(std::string_view text);
const char* switch_fault_option_name(SwitchFault fault);  // "never", "stuck", "broken", "none"

// Applies the table options to `config` after its file was read (or to the defaults):
// reconcile_travel(), the power-up position (--power-up, else the config's x.start_mm /
// y.start_mm, else the middle of the travel), the power-up switch faults, then the plant's own
// consistency check. `power_up` is in table mm, refused outside the hard stops with limits on.
// Throws std::runtime_error.
void set_up_table(SimConfig& config, const std::optional<TablePoint>& power_up,
                  const std::vector<SwitchFaultOption>& faults);

// The machine frame in the plant's table mm: machine zero is where homing puts it, the min
// switch's trip point plus the controller's homing pull-off on each axis (with the default layout,
// -2 mm + 2 mm: table 0). The traces and the plot are in machine mm = table mm - zero.
struct MachineFrame {
  double zero_x_mm = 0;  // table mm of machine zero
  double zero_y_mm = 0;
  TravelLayout x;        // the plant's stops and switches, machine mm
  TravelLayout y;
  bool limits = false;
  TablePoint machine_mm(double table_x_mm, double table_y_mm) const {
    return {table_x_mm - zero_x_mm, table_y_mm - zero_y_mm};
  }
};
MachineFrame machine_frame(const SimConfig& config);

}  // namespace autoseal::sim
