#include "autoseal/sim/sim_config.h"

#include <charconv>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace autoseal::sim {

namespace {

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
  return s;
}

template <typename T>
bool assign(T& field, double value) {
  if (!std::isfinite(value) || value != std::floor(value) ||
      value < static_cast<double>(std::numeric_limits<T>::lowest()) ||
      value > static_cast<double>(std::numeric_limits<T>::max())) {
    return false;
  }
  field = static_cast<T>(value);
  return true;
}

}  // namespace

bool set_controller_param(core::ControllerConfig& c, std::string_view name, double value) {
  if (name == "blend") {
    if (value != 0 && value != 1) return false;
    c.blend = value != 0;
    return true;
  }
#define AUTOSEAL_FIELD(field) \
  if (name == #field) return assign(c.field, value);
  AUTOSEAL_FIELD(counts_per_rev)
  AUTOSEAL_FIELD(lead_um)
  AUTOSEAL_FIELD(step_um)
  AUTOSEAL_FIELD(cruise_speed_q8)
  AUTOSEAL_FIELD(accel_q8)
  AUTOSEAL_FIELD(junction_dv_q8)
  AUTOSEAL_FIELD(min_speed_q8)
  AUTOSEAL_FIELD(tolerance_counts)
  AUTOSEAL_FIELD(settle_speed_counts)
  AUTOSEAL_FIELD(max_codes_ahead)
  AUTOSEAL_FIELD(ff_q8)
  AUTOSEAL_FIELD(kp_q8)
  AUTOSEAL_FIELD(kd_q8)
  AUTOSEAL_FIELD(ki_q8)
  AUTOSEAL_FIELD(integral_limit_pwm)
  AUTOSEAL_FIELD(friction_ff_pwm)
  AUTOSEAL_FIELD(hold_deadband_counts)
  AUTOSEAL_FIELD(link_timeout_ms)
  AUTOSEAL_FIELD(corrupt_nak_interval_ms)
  AUTOSEAL_FIELD(following_error_limit_counts)
  AUTOSEAL_FIELD(stall_pwm)
  AUTOSEAL_FIELD(stall_ms)
#undef AUTOSEAL_FIELD
  return false;
}

std::vector<std::string> controller_param_names() {
  return {"counts_per_rev", "lead_um", "step_um", "cruise_speed_q8", "accel_q8",
          "junction_dv_q8", "min_speed_q8", "blend", "tolerance_counts", "settle_speed_counts",
          "max_codes_ahead", "ff_q8", "kp_q8", "kd_q8", "ki_q8", "integral_limit_pwm",
          "friction_ff_pwm", "hold_deadband_counts", "link_timeout_ms",
          "corrupt_nak_interval_ms", "following_error_limit_counts", "stall_pwm", "stall_ms"};
}

void parse_sim_config(std::string_view text, std::string_view origin, SimConfig& config,
                      std::vector<std::string>* controller_keys) {
  int line_number = 0;
  while (!text.empty()) {
    const size_t eol = text.find('\n');
    std::string_view line = text.substr(0, eol);
    text = eol == std::string_view::npos ? std::string_view{} : text.substr(eol + 1);
    ++line_number;
    if (const size_t hash = line.find('#'); hash != std::string_view::npos) {
      line = line.substr(0, hash);
    }
    line = trim(line);
    if (line.empty()) continue;
    auto fail = [&](const std::string& what) {
      std::ostringstream os;
      os << origin << ":" << line_number << ": " << what;
      throw std::runtime_error(os.str());
    };
    const size_t eq = line.find('=');
    if (eq == std::string_view::npos) fail("expected `key = value`");
    const std::string_view key = trim(line.substr(0, eq));
    const std::string_view value_text = trim(line.substr(eq + 1));
    double value = 0;
    const auto [end, ec] =
        std::from_chars(value_text.data(), value_text.data() + value_text.size(), value);
    if (ec != std::errc{} || end != value_text.data() + value_text.size()) {
      fail("`" + std::string(value_text) + "` is not a number");
    }
    constexpr std::string_view kController = "controller.";
    const bool ok = key.starts_with(kController)
                        ? set_controller_param(config.controller, key.substr(kController.size()), value)
                        : set_plant_param(config.plant, key, value);
    if (!ok) fail("unknown key or value out of range: `" + std::string(key) + "`");
    if (controller_keys != nullptr && key.starts_with(kController)) {
      controller_keys->push_back(std::string(origin) + ":" + std::to_string(line_number) + ": " +
                                 std::string(key));
    }
  }
}

void load_sim_config(const std::string& path, SimConfig& config,
                     std::vector<std::string>* controller_keys) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot read config file " + path);
  std::ostringstream text;
  text << in.rdbuf();
  parse_sim_config(text.str(), path, config, controller_keys);
}

}  // namespace autoseal::sim
