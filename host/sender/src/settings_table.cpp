// The settings list, their checks and the settings file (settings_table.h).
#include "autoseal/sender/settings_table.h"

#include <array>
#include <charconv>
#include <map>

#include "autoseal/controller_params.h"
#include "autoseal/sender/text_format.h"

namespace autoseal::sender {

namespace {

#define AUTOSEAL_SETTING_ROW(type, name, value, lo, hi, meaning) \
  SettingInfo{0, #name, #type, static_cast<int32_t>(value), lo, hi, meaning},
constexpr std::array kRowsWithoutIds = {AUTOSEAL_CONTROLLER_PARAMS(AUTOSEAL_SETTING_ROW)};
#undef AUTOSEAL_SETTING_ROW

constexpr auto numbered() {
  auto rows = kRowsWithoutIds;
  for (size_t i = 0; i < rows.size(); ++i) rows[i].id = static_cast<uint8_t>(i);
  return rows;
}
constexpr auto kRows = numbered();
static_assert(kRows.size() <= 255, "setting ids are one byte");

std::string_view trimmed(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t' || s.front() == '\r')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
  return s;
}

}  // namespace

std::span<const SettingInfo> settings_table() { return kRows; }

const SettingInfo* find_setting(std::string_view name) {
  for (const SettingInfo& s : kRows) {
    if (name == s.name) return &s;
  }
  return nullptr;
}

const SettingInfo* setting_by_id(uint8_t id) { return id < kRows.size() ? &kRows[id] : nullptr; }

std::string range_text(const SettingInfo& s) { return format("%d..%d", s.min, s.max); }

std::optional<int32_t> parse_setting_value(const SettingInfo& s, std::string_view text,
                                           std::string* error) {
  text = trimmed(text);
  int64_t value = 0;
  const auto r = std::from_chars(text.data(), text.data() + text.size(), value);
  if (text.empty() || r.ec != std::errc() || r.ptr != text.data() + text.size()) {
    if (error) {
      *error = format("%s takes a whole number in %s, found '%.*s'", s.name, range_text(s).c_str(),
                      static_cast<int>(text.size()), text.data());
    }
    return std::nullopt;
  }
  if (value < s.min || value > s.max) {
    if (error) {
      *error = format("%s = %lld is out of its range %s (%s)", s.name,
                      static_cast<long long>(value), range_text(s).c_str(), s.meaning);
    }
    return std::nullopt;
  }
  return static_cast<int32_t>(value);
}

SettingsFile parse_settings_file(std::string_view text, std::string_view file_name) {
  SettingsFile out;
  std::map<uint8_t, size_t> seen;
  size_t line_number = 0;
  size_t position = 0;
  const std::string file(file_name);
  while (position <= text.size()) {
    const size_t end = text.find('\n', position);
    std::string_view line =
        text.substr(position, end == std::string_view::npos ? std::string_view::npos : end - position);
    ++line_number;
    const size_t hash = line.find('#');
    if (hash != std::string_view::npos) line = line.substr(0, hash);
    line = trimmed(line);
    if (!line.empty()) {
      const size_t space = line.find_first_of(" \t");
      const std::string_view name = line.substr(0, space);
      const std::string_view value =
          space == std::string_view::npos ? std::string_view{} : trimmed(line.substr(space));
      const SettingInfo* s = find_setting(name);
      std::string problem;
      if (s == nullptr) {
        problem = "unknown setting '" + std::string(name) + "' (sealsend config lists them)";
      } else if (value.empty()) {
        problem = format("%s has no value: expected `%s VALUE` with VALUE in %s", s->name, s->name,
                         range_text(*s).c_str());
      } else if (value.find_first_of(" \t") != std::string_view::npos) {
        problem = format("expected `%s VALUE`, found more after the value", s->name);
      } else if (const auto v = parse_setting_value(*s, value, &problem)) {
        if (const auto before = seen.find(s->id); before != seen.end()) {
          problem = format("%s given twice (first on line %zu)", s->name, before->second);
        } else {
          seen[s->id] = line_number;
          out.assignments.push_back({s->id, *v, line_number});
        }
      }
      if (!problem.empty()) out.errors.push_back(format("%s:%zu: %s", file.c_str(), line_number, problem.c_str()));
    }
    if (end == std::string_view::npos) break;
    position = end + 1;
  }
  return out;
}

std::string format_settings_file(std::span<const int32_t> values, std::string_view origin) {
  std::string out = "# autoseal controller settings (sealsend config save); `name value` per line\n";
  out += "# read back with: sealsend config load FILE\n";
  if (!origin.empty()) out += "# from: " + std::string(origin) + "\n";
  for (size_t i = 0; i < kRows.size() && i < values.size(); ++i) {
    const SettingInfo& s = kRows[i];
    out += format("%-30s %-8d # %s: %s\n", s.name, values[i], range_text(s).c_str(), s.meaning);
  }
  return out;
}

}  // namespace autoseal::sender
