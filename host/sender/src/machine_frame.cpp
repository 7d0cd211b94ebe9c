// The machine frame: units, travel, lattice and typed coordinates (machine_frame.h).
#include "autoseal/sender/machine_frame.h"

#include <charconv>
#include <cmath>
#include <limits>

#include "autoseal/controller_params.h"
#include "autoseal/sender/text_format.h"

namespace autoseal::sender {

namespace {

#define AUTOSEAL_DEFAULT_OF(type, name, value, lo, hi, meaning) \
  [[maybe_unused]] constexpr int32_t k_default_##name = static_cast<int32_t>(value);
AUTOSEAL_CONTROLLER_PARAMS(AUTOSEAL_DEFAULT_OF)
#undef AUTOSEAL_DEFAULT_OF

std::string_view trimmed(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  return s;
}

}  // namespace

MachineGeometry MachineGeometry::of(const HelloMsg& hello) {
  MachineGeometry g;
  g.counts_per_step = hello.counts_per_step;
  g.step_um = hello.step_um;
  g.travel_x_mm = hello.travel_x_mm;
  g.travel_y_mm = hello.travel_y_mm;
  return g;
}

MachineGeometry MachineGeometry::defaults() {
  MachineGeometry g;
  g.counts_per_step = static_cast<uint16_t>(static_cast<uint32_t>(k_default_counts_per_rev) *
                                            k_default_step_um / k_default_lead_um);
  g.step_um = static_cast<uint16_t>(k_default_step_um);
  g.travel_x_mm = static_cast<uint16_t>(k_default_travel_x_mm);
  g.travel_y_mm = static_cast<uint16_t>(k_default_travel_y_mm);
  return g;
}

double MachineGeometry::mm_of_counts(int64_t counts) const {
  return static_cast<double>(counts) * step_um / counts_per_step / 1000.0;
}

std::optional<int32_t> MachineGeometry::counts_of_mm(double mm) const {
  const double counts = std::round(mm * 1000.0 * counts_per_step / step_um);
  if (!std::isfinite(counts) || counts > std::numeric_limits<int32_t>::max() ||
      counts < std::numeric_limits<int32_t>::min()) {
    return std::nullopt;
  }
  return static_cast<int32_t>(counts);
}

int32_t MachineGeometry::max_x_steps() const {
  return static_cast<int32_t>(static_cast<uint32_t>(travel_x_mm) * 1000u / step_um);
}

int32_t MachineGeometry::max_y_steps() const {
  return static_cast<int32_t>(static_cast<uint32_t>(travel_y_mm) * 1000u / step_um);
}

bool MachineGeometry::inside_mm(MachineMm p) const {
  return p.x >= 0.0 && p.y >= 0.0 && p.x <= travel_x_mm && p.y <= travel_y_mm;
}

bool MachineGeometry::inside_steps(LatticePoint p) const {
  return p.x >= 0 && p.y >= 0 && p.x <= max_x_steps() && p.y <= max_y_steps();
}

std::string MachineGeometry::travel_text() const {
  return format("0..%u x 0..%u mm", travel_x_mm, travel_y_mm);
}

LatticeStart round_to_lattice(const MachineGeometry& geometry, MachineMm requested) {
  LatticeStart s;
  s.requested = requested;
  const double step = geometry.step_mm();
  const double x = std::round(requested.x / step);
  const double y = std::round(requested.y / step);
  constexpr double kLimit = 1e9;  // far beyond any travel; keeps the cast defined
  s.steps = {static_cast<int32_t>(std::fmax(-kLimit, std::fmin(kLimit, x))),
             static_cast<int32_t>(std::fmax(-kLimit, std::fmin(kLimit, y)))};
  s.mm = {geometry.mm_of_steps(s.steps.x), geometry.mm_of_steps(s.steps.y)};
  s.moved = std::fabs(s.mm.x - requested.x) > 0.001 || std::fabs(s.mm.y - requested.y) > 0.001;
  return s;
}

std::optional<TravelExit> first_exit_from_travel(const MachineGeometry& geometry,
                                                 std::span<const DirectionCode> codes,
                                                 uint32_t first_index, LatticePoint start) {
  auto exit_at = [&](bool at_start, uint32_t index, LatticePoint p) {
    return TravelExit{at_start, index, p, {geometry.mm_of_steps(p.x), geometry.mm_of_steps(p.y)}};
  };
  if (!geometry.inside_steps(start)) return exit_at(true, first_index, start);
  LatticePoint p = start;
  for (size_t i = first_index; i < codes.size(); ++i) {
    const StepDelta d = delta_of(codes[i]);
    p.x += d.dx;
    p.y += d.dy;
    if (!geometry.inside_steps(p)) return exit_at(false, static_cast<uint32_t>(i), p);
  }
  return std::nullopt;
}

LatticePoint position_before(std::span<const DirectionCode> codes, uint32_t from, uint32_t index,
                             LatticePoint start) {
  LatticePoint p = start;
  for (size_t i = from; i < index && i < codes.size(); ++i) {
    const StepDelta d = delta_of(codes[i]);
    p.x += d.dx;
    p.y += d.dy;
  }
  return p;
}

std::optional<double> parse_mm(std::string_view text) {
  text = trimmed(text);
  if (!text.empty() && text.front() == '+') text.remove_prefix(1);
  double value = 0.0;
  const auto r = std::from_chars(text.data(), text.data() + text.size(), value);
  if (text.empty() || r.ec != std::errc() || r.ptr != text.data() + text.size() ||
      !std::isfinite(value)) {
    return std::nullopt;
  }
  return value;
}

std::optional<MachineMm> parse_point_option(std::string_view text, std::string* error) {
  const size_t comma = text.find(',');
  if (comma == std::string_view::npos || text.find(',', comma + 1) != std::string_view::npos) {
    if (error) *error = "expected X,Y in mm (two numbers and a comma, e.g. 120,80.5), found '" +
                        std::string(text) + "'";
    return std::nullopt;
  }
  const auto x = parse_mm(text.substr(0, comma));
  const auto y = parse_mm(text.substr(comma + 1));
  if (!x || !y) {
    if (error) *error = "expected X,Y in mm with numbers on both sides of the comma, found '" +
                        std::string(text) + "'";
    return std::nullopt;
  }
  return MachineMm{*x, *y};
}

std::string mm_text(MachineMm p) { return format("(%.3f, %.3f) mm", p.x, p.y); }

}  // namespace autoseal::sender
