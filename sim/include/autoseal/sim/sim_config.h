// sealsim's --config file: plain `key = value` lines, `#` starts a comment. Plant keys are those
// of set_plant_param (motor.*, x.*, y.*, switch.*, substep_s, limits, seed); controller keys
// start with `controller.`.
#pragma once

#include <span>
#include <utility>
#include <string>
#include <string_view>
#include <vector>

#include "autoseal/core/controller_config.h"
#include "autoseal/sim/plant.h"

namespace autoseal::sim {

struct SimConfig {
  PlantParams plant;
  core::ControllerConfig controller;
  // Every key a config file set, as written (`x.travel_mm`, `controller.travel_x_mm`), with its
  // `origin:line`: what reconcile_travel() needs to tell a value given from a default.
  std::vector<std::pair<std::string, std::string>> keys_set;
  bool was_set(std::string_view key) const;
};

// One controller parameter of AUTOSEAL_CONTROLLER_PARAMS (controller_config.h): valid values are
// whole numbers min..max.
struct ControllerParam {
  const char* name;  // without the `controller.` prefix
  double min;
  double max;
  double default_value;
  const char* meaning;
};
// Every controller parameter, in the list's order.
std::span<const ControllerParam> controller_params();

// Sets one controller parameter by name (without the `controller.` prefix) if the value is a
// whole number inside its range.
ParamResult set_controller_param(core::ControllerConfig& config, std::string_view name, double value);
std::vector<std::string> controller_param_names();
// The controller keys with range, default and meaning: for sealsim --help.
std::string controller_params_help();
// The same as a Markdown table: docs/architecture.md holds it (a test compares them).
std::string controller_params_markdown();

// Reads `path` over `config`. Throws std::runtime_error with file:line for anything it cannot
// use (unknown key, bad number, a value out of its range: named with the value and the range), so
// a typo never goes unnoticed. `controller_keys`, if given, receives `file:line: key` for every
// `controller.` key set (sealsim --firmware refuses them).
// The simulated table's travel is the controller's travel setting, per axis: a config that sets
// only one of `x.travel_mm` and `controller.travel_x_mm` (or the `y` pair) sets both; one that
// sets both to different values, or a plant travel the controller cannot take (not a whole
// number of mm inside controller.travel_x_mm's range), is refused with both keys, their lines and
// values. Neither set: the controller's (default 500 x 400 mm) for both. Throws
// std::runtime_error.
void reconcile_travel(SimConfig& config);

void load_sim_config(const std::string& path, SimConfig& config,
                     std::vector<std::string>* controller_keys = nullptr);
// Same for text already in memory; `origin` names it in errors.
void parse_sim_config(std::string_view text, std::string_view origin, SimConfig& config,
                      std::vector<std::string>* controller_keys = nullptr);

}  // namespace autoseal::sim
