// sealsim's table options and machine frame (see table_options.h).
#include "table_options.h"

#include <cctype>
#include <charconv>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace autoseal::sim {

namespace {

std::string number(double v) {
  std::ostringstream os;
  os << v;
  return os.str();
}

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  return s;
}

std::optional<double> to_number(std::string_view text) {
  text = trim(text);
  double v = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (text.empty() || ec != std::errc{} || end != text.data() + text.size() || !std::isfinite(v)) {
    return std::nullopt;
  }
  return v;
}

}  // namespace

TablePoint parse_xy(std::string_view text, std::string_view option) {
  const size_t comma = text.find(',');
  const std::optional<double> x =
      comma == std::string_view::npos ? std::nullopt : to_number(text.substr(0, comma));
  const std::optional<double> y =
      comma == std::string_view::npos ? std::nullopt : to_number(text.substr(comma + 1));
  if (!x || !y) {
    throw std::runtime_error(std::string(option) + " `" + std::string(text) +
                             "`: expected X,Y in mm, two numbers with a comma (e.g. 250,200)");
  }
  return {*x, *y};
}

const char* switch_fault_option_name(SwitchFault fault) {
  switch (fault) {
    case SwitchFault::kNone: return "none";
    case SwitchFault::kNeverTriggers: return "never";
    case SwitchFault::kStuckPressed: return "stuck";
    case SwitchFault::kBrokenWire: return "broken";
  }
  return "?";
}

SwitchFaultOption parse_switch_fault(std::string_view text) {
  const auto fail = [&](const std::string& what) {
    throw std::runtime_error("--switch-fault `" + std::string(text) + "`: " + what +
                             " (expected SWITCH=KIND[@S]: SWITCH X-min, X-max, Y-min or Y-max; "
                             "KIND never, stuck, broken or none; S simulated seconds)");
  };
  const size_t eq = text.find('=');
  if (eq == std::string_view::npos) fail("no `=`");
  const std::string_view name = trim(text.substr(0, eq));
  std::string_view kind = trim(text.substr(eq + 1));
  SwitchFaultOption out{LimitSwitch::kXMin, SwitchFault::kNone, std::nullopt};
  bool found = false;
  for (int i = 0; i < kLimitSwitchCount; ++i) {
    const auto s = static_cast<LimitSwitch>(i);
    std::string lower = switch_name(s);
    for (char& c : lower) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    if (name == switch_name(s) || name == lower) {
      out.which = s;
      found = true;
    }
  }
  if (!found) fail("unknown switch `" + std::string(name) + "`");
  if (const size_t at = kind.find('@'); at != std::string_view::npos) {
    const std::optional<double> s = to_number(kind.substr(at + 1));
    if (!s || *s < 0) fail("`" + std::string(kind.substr(at + 1)) + "` is not a time >= 0 s");
    out.at_s = *s;
    kind = trim(kind.substr(0, at));
  }
  found = false;
  for (const SwitchFault f : {SwitchFault::kNone, SwitchFault::kNeverTriggers,
                              SwitchFault::kStuckPressed, SwitchFault::kBrokenWire}) {
    if (kind == switch_fault_option_name(f)) {
      out.fault = f;
      found = true;
    }
  }
  if (!found) fail("unknown fault `" + std::string(kind) + "`");
  return out;
}

void set_up_table(SimConfig& config, const std::optional<TablePoint>& power_up,
                  const std::vector<SwitchFaultOption>& faults) {
  reconcile_travel(config);
  PlantParams& p = config.plant;
  const MachineFrame frame = machine_frame(config);
  if (power_up) {
    p.x.start_mm = power_up->x_mm;
    p.y.start_mm = power_up->y_mm;
    if (p.limits) {
      for (const bool x_axis : {true, false}) {
        const AxisParams& a = x_axis ? p.x : p.y;
        const TravelLayout t = travel_layout(a);
        if (a.start_mm >= t.min_stop_mm && a.start_mm <= t.max_stop_mm) continue;
        std::ostringstream os;
        os << "--power-up " << number(power_up->x_mm) << "," << number(power_up->y_mm) << ": "
           << (x_axis ? "X " : "Y ") << number(a.start_mm) << " mm lies outside the hard stops ["
           << number(t.min_stop_mm) << ", " << number(t.max_stop_mm) << "] mm (table mm; the "
           << (x_axis ? "X" : "Y") << " travel is 0 .. " << number(a.travel_mm) << " mm)";
        throw std::runtime_error(os.str());
      }
    }
  } else {
    if (!config.was_set("x.start_mm")) p.x.start_mm = frame.zero_x_mm + p.x.travel_mm / 2;
    if (!config.was_set("y.start_mm")) p.y.start_mm = frame.zero_y_mm + p.y.travel_mm / 2;
  }
  for (const SwitchFaultOption& f : faults) {
    if (f.at_s) continue;  // injected later, by the fault schedule
    AxisParams& a = axis_of(f.which) == Axis::kX ? p.x : p.y;
    (is_min_switch(f.which) ? a.min_switch_fault : a.max_switch_fault) = f.fault;
  }
  if (const std::string error = plant_params_error(p); !error.empty()) {
    throw std::runtime_error(error);
  }
}

MachineFrame machine_frame(const SimConfig& config) {
  MachineFrame f;
  const double pulloff_mm = config.controller.homing_pulloff_um / 1000.0;
  f.zero_x_mm = config.plant.x.min_switch_mm + pulloff_mm;
  f.zero_y_mm = config.plant.y.min_switch_mm + pulloff_mm;
  const auto shifted = [](TravelLayout t, double zero) {
    return TravelLayout{t.min_stop_mm - zero, t.min_switch_mm - zero, t.max_switch_mm - zero,
                        t.max_stop_mm - zero};
  };
  f.x = shifted(travel_layout(config.plant.x), f.zero_x_mm);
  f.y = shifted(travel_layout(config.plant.y), f.zero_y_mm);
  f.limits = config.plant.limits;
  return f;
}

}  // namespace autoseal::sim
