#include "autoseal/sim/sim_config.h"

#include <charconv>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <limits>
#include <optional>
#include <sstream>
#include <utility>
#include <stdexcept>

namespace autoseal::sim {

namespace {

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
  return s;
}

// The controller list of controller_config.h as data: name, range, default and meaning.
const ControllerParam kControllerParams[] = {
#define AUTOSEAL_PARAM_INFO(type, name, value, lo, hi, meaning) \
  {#name, lo, hi, static_cast<double>(value), meaning},
    AUTOSEAL_CONTROLLER_PARAMS(AUTOSEAL_PARAM_INFO)
#undef AUTOSEAL_PARAM_INFO
};

// Every parameter is a whole number inside its range (checked in double, before any cast, so
// nothing above the field's type is truncated).
bool in_param_range(double value, double lo, double hi) {
  return std::isfinite(value) && value == std::floor(value) && value >= lo && value <= hi;
}

std::string number(double value) {
  std::ostringstream os;
  os << value;
  return os.str();
}

std::string range_text(double lo, double hi, bool integer) {
  return (integer ? "whole number " : "") + number(lo) + " .. " + number(hi);
}

}  // namespace

std::span<const ControllerParam> controller_params() { return kControllerParams; }

ParamResult set_controller_param(core::ControllerConfig& c, std::string_view name, double value) {
#define AUTOSEAL_PARAM_SET(type, field, dflt, lo, hi, meaning)     \
  if (name == #field) {                                            \
    if (!in_param_range(value, lo, hi)) return ParamResult::kOutOfRange; \
    c.field = static_cast<type>(value);                            \
    return ParamResult::kSet;                                      \
  }
  AUTOSEAL_CONTROLLER_PARAMS(AUTOSEAL_PARAM_SET)
#undef AUTOSEAL_PARAM_SET
  return ParamResult::kUnknown;
}

std::vector<std::string> controller_param_names() {
  std::vector<std::string> names;
  for (const ControllerParam& p : kControllerParams) names.emplace_back(p.name);
  return names;
}

std::string controller_params_help() {
  std::ostringstream os;
  os << "Controller keys of --config (controller.<name> = value, whole numbers; host core only):\n";
  for (const ControllerParam& p : kControllerParams) {
    os << "  controller." << p.name << "  " << number(p.min) << " .. " << number(p.max)
       << " (default " << number(p.default_value) << "): " << p.meaning << "\n";
  }
  os << "  and counts_per_rev * step_um / lead_um (counts per step) must be 1 .. 65535.\n";
  return os.str();
}

std::string controller_params_markdown() {
  std::ostringstream os;
  os << "| key | default | range | meaning |\n|---|---|---|---|\n";
  for (const ControllerParam& p : kControllerParams) {
    os << "| `controller." << p.name << "` | " << number(p.default_value) << " | "
       << number(p.min) << " .. " << number(p.max) << " | " << p.meaning << " |\n";
  }
  return os.str();
}

void parse_sim_config(std::string_view text, std::string_view origin, SimConfig& config,
                      std::vector<std::string>* controller_keys) {
  int line_number = 0;
  int geometry_line = 0;  // the last line that set a key counts_per_step depends on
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
    const bool controller = key.starts_with(kController);
    const std::string_view name = controller ? key.substr(kController.size()) : key;
    const ParamResult result = controller ? set_controller_param(config.controller, name, value)
                                          : set_plant_param(config.plant, name, value);
    if (result == ParamResult::kUnknown) fail("unknown key `" + std::string(key) + "`");
    if (result == ParamResult::kOutOfRange) {
      std::string range;
      if (controller) {
        for (const ControllerParam& p : kControllerParams) {
          if (name == p.name) range = range_text(p.min, p.max, true);
        }
      } else if (const std::optional<ParamRange> r = plant_param_range(name)) {
        range = range_text(r->min, r->max, r->integer);
      }
      fail("`" + std::string(key) + "` = " + std::string(value_text) + " is out of range: " +
           range);
    }
    config.keys_set.emplace_back(std::string(key),
                                 std::string(origin) + ":" + std::to_string(line_number));
    if (controller && (name == "counts_per_rev" || name == "step_um" || name == "lead_um")) {
      geometry_line = line_number;
    }
    if (controller_keys != nullptr && controller) {
      controller_keys->push_back(std::string(origin) + ":" + std::to_string(line_number) + ": " +
                                 std::string(key));
    }
  }
  const uint32_t cps = core::counts_per_step_wide(config.controller);
  if (cps < 1 || cps > 65535) {
    std::ostringstream os;
    os << origin << ":" << geometry_line << ": counts per step = controller.counts_per_rev ("
       << config.controller.counts_per_rev << ") * controller.step_um (" << config.controller.step_um
       << ") / controller.lead_um (" << config.controller.lead_um << ") = " << cps
       << " is out of range: 1 .. 65535";
    throw std::runtime_error(os.str());
  }
  // The rest of core::in_range: the speeds in mm/s for this geometry, and the travel in counts.
  const core::ControllerConfig& c = config.controller;
  const std::pair<const char*, uint16_t> speeds[] = {
      {"travel_speed_mm_s", c.travel_speed_mm_s},
      {"jog_unhomed_mm_s", c.jog_unhomed_mm_s},
      {"homing_seek_mm_s", c.homing_seek_mm_s},
      {"homing_feed_mm_s", c.homing_feed_mm_s}};
  for (const auto& [name, mm_s] : speeds) {
    const uint32_t q8 = core::speed_q8_of_mm_s(mm_s, c);
    if (q8 < 1 || q8 > static_cast<uint32_t>(core::kMaxSpeedQ8)) {
      std::ostringstream os;
      os << origin << ": controller." << name << " = " << mm_s << " mm/s is " << q8
         << " Q8 counts per tick with controller.counts_per_rev = " << c.counts_per_rev
         << " and controller.lead_um = " << c.lead_um << ": out of range 1 .. "
         << core::kMaxSpeedQ8 << " (the servo's velocity clamp)";
      throw std::runtime_error(os.str());
    }
  }
  if (!core::consistent(c)) {
    throw std::runtime_error(std::string(origin) +
                             ": the longer travel plus controller.homing_margin_mm is more than "
                             "2^30 counts with this counts_per_rev and lead_um");
  }
  if (const std::string error = plant_params_error(config.plant); !error.empty()) {
    throw std::runtime_error(std::string(origin) + ": " + error);
  }
}

bool SimConfig::was_set(std::string_view key) const {
  for (const auto& [k, where] : keys_set) {
    if (k == key) return true;
  }
  return false;
}

namespace {

// Where `key` was set last ("file:line"), for the messages.
std::string where_set(const SimConfig& config, std::string_view key) {
  std::string where;
  for (const auto& [k, w] : config.keys_set) {
    if (k == key) where = w;
  }
  return where;
}

void reconcile_axis(SimConfig& config, AxisParams& plant, uint16_t& controller,
                    std::string_view plant_key, std::string_view controller_key) {
  const bool plant_set = config.was_set(plant_key);
  const bool controller_set = config.was_set(controller_key);
  if (!plant_set) {
    plant.travel_mm = controller;
    return;
  }
  const std::string plant_text = std::string(plant_key) + " = " + number(plant.travel_mm);
  if (controller_set && plant.travel_mm != controller) {
    throw std::runtime_error(
        where_set(config, plant_key) + ": " + plant_text + " and " +
        where_set(config, controller_key) + ": " + std::string(controller_key) + " = " +
        number(controller) +
        " differ: the simulated table's travel is the controller's travel setting; set one of "
        "them (the other follows) or both to the same value");
  }
  const std::string name(controller_key.substr(std::string_view("controller.").size()));
  const ParamResult r = set_controller_param(config.controller, name, plant.travel_mm);
  if (r != ParamResult::kSet) {
    std::string range;
    for (const ControllerParam& p : kControllerParams) {
      if (name == p.name) range = range_text(p.min, p.max, true);
    }
    throw std::runtime_error(where_set(config, plant_key) + ": " + plant_text +
                             " cannot be the controller's travel setting " +
                             std::string(controller_key) + ": it takes mm as a " + range);
  }
}

}  // namespace

void reconcile_travel(SimConfig& config) {
  reconcile_axis(config, config.plant.x, config.controller.travel_x_mm, "x.travel_mm",
                 "controller.travel_x_mm");
  reconcile_axis(config, config.plant.y, config.controller.travel_y_mm, "y.travel_mm",
                 "controller.travel_y_mm");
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
