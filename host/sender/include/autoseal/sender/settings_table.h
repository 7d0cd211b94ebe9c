// The controller's settings as sealsend knows them: one row per entry of
// AUTOSEAL_CONTROLLER_PARAMS (controller_params.h), in its order (the row's index is the
// setting's wire id), with its type, default, range and meaning; the value checks a user's
// `config set` and `config load` get before anything is sent; and the settings file (`name
// value` lines) that `config save` writes and `config load` reads.
#ifndef AUTOSEAL_SENDER_SETTINGS_TABLE_H
#define AUTOSEAL_SENDER_SETTINGS_TABLE_H

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace autoseal::sender {

struct SettingInfo {
  uint8_t id;
  const char* name;
  const char* type;  // "uint16_t", "int32_t", "bool", ...
  int32_t default_value;
  int32_t min;
  int32_t max;
  const char* meaning;
};

std::span<const SettingInfo> settings_table();
const SettingInfo* find_setting(std::string_view name);
const SettingInfo* setting_by_id(uint8_t id);

// "travel_x_mm must be 10..2000" style range text: "10..2000".
std::string range_text(const SettingInfo& s);

// A setting's value as the user typed it: a whole number (bool: 0 or 1) inside the range.
// nullopt with `error` naming the setting, what was found and the range.
std::optional<int32_t> parse_setting_value(const SettingInfo& s, std::string_view text,
                                           std::string* error);

struct SettingAssignment {
  uint8_t id = 0;
  int32_t value = 0;
  size_t line = 0;  // 1-based line in its file (0: not from a file)
};

// A settings file: `name value` per line, `#` comments and blank lines ignored. Every line is
// checked; each problem is one "file:line: ..." entry in `errors` (unknown name, malformed or
// out-of-range value, a name given twice). The assignments are only meaningful without errors.
struct SettingsFile {
  std::vector<SettingAssignment> assignments;
  std::vector<std::string> errors;
};
SettingsFile parse_settings_file(std::string_view text, std::string_view file_name);

// The file `config save` writes: a comment header, then every setting as `name value` with its
// range and meaning as a comment, in list order. `values[i]` is setting i's value.
std::string format_settings_file(std::span<const int32_t> values, std::string_view origin);

}  // namespace autoseal::sender

#endif  // AUTOSEAL_SENDER_SETTINGS_TABLE_H
