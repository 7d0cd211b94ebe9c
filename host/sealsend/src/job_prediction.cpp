// The job's prediction (job_prediction.h).
#include "job_prediction.h"

#include <algorithm>
#include <string>

#include "autoseal/core/code_queue.h"
#include "autoseal/core/motion.h"
#include "autoseal/sender/settings_table.h"

namespace autoseal::sealsend {

JobPrediction predict_job(const std::vector<DirectionCode>& codes, const core::ControllerConfig& config,
                          const bead::DispenserParams& dispenser) {
  JobPrediction p;
  const double mm_per_count = config.lead_um / 1000.0 / config.counts_per_rev;
  p.bead_mm_s = core::mm_s_of_speed_q8(config.cruise_speed_q8, config);
  core::CodeQueueStorage storage{};
  core::CodeQueue queue(storage);
  queue.reset(0);
  core::PathReference reference;
  reference.reset(0, config.counts_per_step());
  bead::Dispenser nozzle(dispenser);
  bead::BeadProfile bead;
  bead.start({0, 0});
  const uint32_t end = static_cast<uint32_t>(codes.size());
  const uint8_t ahead = config.blend ? config.max_codes_ahead : 1;
  uint32_t queued = 0;
  uint64_t tick = 0;
  long x = 0, y = 0;
  for (DirectionCode c : codes) {
    x += delta_of(c).dx;
    y += delta_of(c).dy;
  }
  p.closed = end > 0 && x == 0 && y == 0;
  // The controller's loop, as far as the reference and the valve go: codes are there as fast as
  // the queue takes them, done as the reference passes them, and the carriage on the servos'
  // smoothed reference (smoothed_step, each axis's lead over it kept here as the servo keeps it).
  int32_t lead_x = 0, lead_y = 0;
  const auto caught_up = [&] { return ((lead_x | lead_y) & ~core::AxisServo::kCaughtUpLeadQ8) == 0; };
  const auto carriage = [&] {
    return bead::BeadPoint{(reference.position_x_counts() - lead_x / 256.0) * mm_per_count,
                           (reference.position_y_counts() - lead_y / 256.0) * mm_per_count};
  };
  while (reference.index() < end || reference.moving() || !caught_up()) {
    while (queued < end && queue.push(codes[queued])) ++queued;
    while (queue.done_index() < reference.index()) queue.pop();
    const uint32_t available = std::min(queue.done_index() + ahead, queue.next_index());
    if (tick >= config.nozzle_settle_ms) reference.tick(queue, available, false, config);
    core::smoothed_step(&lead_x, reference.velocity_x_q8());
    core::smoothed_step(&lead_y, reference.velocity_y_q8());
    bead.deposit(carriage(), nozzle.step(core::valve_open_for(true, reference), 1.0));
    ++tick;
  }
  p.time_s = static_cast<double>(tick) * core::kControlPeriodUs / 1e6;
  p.path_mm = bead.length_mm();
  bead.end_path();
  // What still flows after the last code lands where the carriage stopped.
  const bead::BeadPoint last = carriage();
  for (int ms = 0; ms < 60'000 && nozzle.active(); ++ms) bead.deposit(last, nozzle.step(false, 1.0));
  const double nominal = p.bead_mm_s > 0 ? dispenser.flow_mm3_s / p.bead_mm_s : 0;
  p.bead = bead.figures(nominal, p.closed);
  return p;
}

std::variant<core::ControllerConfig, size_t> config_of(const std::vector<sender::SettingAssignment>& settings) {
  core::ControllerConfig config;
  for (size_t i = 0; i < settings.size(); ++i) {
    if (!core::put_setting(&config, settings[i].id, settings[i].value)) return i;
  }
  if (!core::consistent(config)) return settings.size();
  return config;
}

std::optional<core::ControllerConfig> config_of_settings(const std::vector<std::optional<int32_t>>& settings,
                                                         std::string* problem) {
  if (settings.empty()) {
    *problem = "the controller's settings were not read (its list differs from this sealsend's, or "
               "the link failed before the job)";
    return std::nullopt;
  }
  // By its name where this sealsend knows the id (the list matched the controller's).
  const auto name = [](size_t id) {
    const sender::SettingInfo* info = sender::setting_by_id(static_cast<uint8_t>(id));
    return info != nullptr ? std::string(info->name) : "number " + std::to_string(id);
  };
  std::vector<sender::SettingAssignment> values;
  for (size_t id = 0; id < settings.size(); ++id) {
    if (!settings[id]) {
      *problem = "the controller did not answer for setting " + name(id);
      return std::nullopt;
    }
    values.push_back({static_cast<uint8_t>(id), *settings[id], 0});
  }
  const auto config = config_of(values);
  if (const auto* config_ok = std::get_if<core::ControllerConfig>(&config)) return *config_ok;
  const size_t refused = std::get<size_t>(config);
  if (refused < values.size()) {
    *problem = "the controller's setting " + name(refused) + " = " + std::to_string(values[refused].value) +
               " is outside this sealsend's range for it";
  } else {
    *problem = "the controller's settings do not go together for this sealsend's path reference";
  }
  return std::nullopt;
}

nlohmann::json prediction_json(const JobPrediction& p, const std::string& settings) {
  const bead::BeadFigures& bf = p.bead;
  return {{"settings", settings},
          {"time_s", p.time_s},
          {"path_mm", p.path_mm},
          {"bead_mm_s", p.bead_mm_s},
          {"bead_cv", bf.cv},
          {"bead_min_ratio", bf.min_ratio},
          {"bead_max_ratio", bf.max_ratio},
          {"bead_blob_bins", bf.blobs},
          {"bead_gap_bins", bf.gaps},
          {"closed", bf.closed},
          {"closure_gap_mm", bf.closure_gap_mm},
          {"closure_excess_mm", bf.closure_excess_mm}};
}

}  // namespace autoseal::sealsend
