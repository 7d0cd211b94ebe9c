// What a job will do, before it runs (`sealsend --dry-run`): the firmware core's own path
// reference (firmware/core's PathReference, compiled for the host) run tick by tick over the
// codes, faster than real time, with the core's valve rule (valve_open_for) feeding the bead
// model of host/bead, as sealsim's bead would get it. The carriage is taken to be on the servos'
// smoothed reference (core::smoothed_step; it follows that within a few hundredths of a mm), so
// the time is the nozzle's settling at START, then the run until the smoothed reference rests on
// the last code.
#ifndef AUTOSEAL_SEALSEND_JOB_PREDICTION_H
#define AUTOSEAL_SEALSEND_JOB_PREDICTION_H

#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "autoseal/bead/bead_profile.h"
#include "autoseal/bead/dispenser.h"
#include "autoseal/core/controller_config.h"
#include "autoseal/direction_code.h"
#include "autoseal/sender/settings_table.h"

namespace autoseal::sealsend {

struct JobPrediction {
  double time_s = 0;        // START to the last code done
  double path_mm = 0;       // the smoothed reference's path
  double bead_mm_s = 0;     // the speed nominal is taken at (the cruise speed)
  bool closed = false;      // the codes end on their start
  bead::BeadFigures bead;
};

// `codes`: those the job runs (from its first index on). `config` must be in range
// (core::in_range).
JobPrediction predict_job(const std::vector<DirectionCode>& codes, const core::ControllerConfig& config,
                          const bead::DispenserParams& dispenser);

// The default config with each (id, value) of `settings` put into it, in order: the config, or
// the position in `settings` of the first value the config refuses (core::put_setting), or
// settings.size() when each fits but the set does not go together (core::consistent). The one
// rule by which both a controller's settings (line 0) and a settings file become a config.
std::variant<core::ControllerConfig, size_t> config_of(const std::vector<sender::SettingAssignment>& settings);

// The controller's settings as `config` reads them (by id) in a config for predict_job; nullopt
// with the reason in *problem when one is missing, refused or the set is not consistent.
std::optional<core::ControllerConfig> config_of_settings(const std::vector<std::optional<int32_t>>& settings,
                                                         std::string* problem);

// The prediction's figures as --dry-run --json and the job log give them; `settings` says whose.
nlohmann::json prediction_json(const JobPrediction& p, const std::string& settings);

}  // namespace autoseal::sealsend

#endif  // AUTOSEAL_SEALSEND_JOB_PREDICTION_H
