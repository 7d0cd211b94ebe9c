// sealsim's --config file: plain `key = value` lines, `#` starts a comment. Plant keys are those
// of set_plant_param (motor.*, x.*, y.*, substep_s); controller keys start with `controller.`.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "autoseal/core/controller_config.h"
#include "autoseal/sim/plant.h"

namespace autoseal::sim {

struct SimConfig {
  PlantParams plant;
  core::ControllerConfig controller;
};

// Sets one controller parameter by name (without the `controller.` prefix); false if unknown or
// out of range.
bool set_controller_param(core::ControllerConfig& config, std::string_view name, double value);
std::vector<std::string> controller_param_names();

// Reads `path` over `config`. Throws std::runtime_error with file:line for anything it cannot
// use (unknown key, bad number), so a typo never goes unnoticed. `controller_keys`, if given,
// receives `file:line: key` for every `controller.` key set (sealsim --firmware refuses them).
void load_sim_config(const std::string& path, SimConfig& config,
                     std::vector<std::string>* controller_keys = nullptr);
// Same for text already in memory; `origin` names it in errors.
void parse_sim_config(std::string_view text, std::string_view origin, SimConfig& config,
                      std::vector<std::string>* controller_keys = nullptr);

}  // namespace autoseal::sim
