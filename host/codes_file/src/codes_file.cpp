#include "autoseal/codes_file.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <sstream>
#include <system_error>

#include "autoseal/atomic_write.h"

namespace autoseal {

namespace {

std::string location_prefix(const std::string& file, std::size_t line, std::size_t column) {
  std::string text = file;
  if (line > 0) {
    text += ":" + std::to_string(line);
    if (column > 0) {
      text += ":" + std::to_string(column);
    }
  }
  return text;
}

bool is_separator(char c) { return c == ' ' || c == '\t' || c == '\r' || c == ',' || c == '\v' || c == '\f'; }

std::string quoted(std::string_view token) {
  std::string text = "'";
  for (const char c : token) {
    const auto byte = static_cast<unsigned char>(c);
    if (byte < 0x20 || byte >= 0x7f) {
      static constexpr char kHex[] = "0123456789abcdef";
      text += "\\x";
      text += kHex[byte >> 4];
      text += kHex[byte & 0xf];
    } else {
      text += c;
    }
  }
  return text + "'";
}

std::string_view trim(std::string_view text) {
  while (!text.empty() && (text.front() == ' ' || text.front() == '\t')) {
    text.remove_prefix(1);
  }
  while (!text.empty() && (text.back() == ' ' || text.back() == '\t' || text.back() == '\r')) {
    text.remove_suffix(1);
  }
  return text;
}

std::string format_number(double value) {
  char buffer[64];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, value);
  return std::string(buffer, result.ptr);
}

// Parses one header line's value; `column` is where the value starts, for error messages.
class HeaderParser {
 public:
  HeaderParser(const std::string& file, std::size_t line, std::size_t column)
      : file_(file), line_(line), column_(column) {}

  [[noreturn]] void fail(const std::string& problem) const {
    throw CodesFileError(file_, line_, column_, problem);
  }

  double number(std::string_view key, std::string_view value, bool positive) const {
    double parsed = 0.0;
    const auto result = std::from_chars(value.data(), value.data() + value.size(), parsed);
    if (value.empty() || result.ec != std::errc() || result.ptr != value.data() + value.size() ||
        !std::isfinite(parsed)) {
      fail("expected a number for '" + std::string(key) + "', found " + quoted(value));
    }
    if (positive && !(parsed > 0.0)) {
      fail("expected a positive number for '" + std::string(key) + "', found " + quoted(value));
    }
    return parsed;
  }

  PointXY point(std::string_view key, std::string_view value) const {
    const std::size_t split = value.find_first_of(" \t");
    if (split == std::string_view::npos) {
      fail("expected two numbers 'X Y' for '" + std::string(key) + "', found " + quoted(value));
    }
    const std::string_view x_text = value.substr(0, split);
    const std::string_view y_text = trim(value.substr(split));
    if (y_text.find_first_of(" \t") != std::string_view::npos) {
      fail("expected two numbers 'X Y' for '" + std::string(key) + "', found " + quoted(value));
    }
    return PointXY{number(key, x_text, false), number(key, y_text, false)};
  }

  std::size_t count(std::string_view value) const {
    std::size_t parsed = 0;
    const auto result = std::from_chars(value.data(), value.data() + value.size(), parsed);
    if (value.empty() || result.ec != std::errc() || result.ptr != value.data() + value.size()) {
      fail("expected a whole number for 'count', found " + quoted(value));
    }
    return parsed;
  }

 private:
  const std::string& file_;
  std::size_t line_;
  std::size_t column_;
};

void parse_header_line(std::string_view line, std::size_t line_number, const std::string& file,
                       CodesFile& out, std::size_t& count_line) {
  // `line` starts with '#'. A comment without "key:" is ignored.
  std::string_view body = line.substr(1);
  const std::size_t colon = body.find(':');
  if (colon == std::string_view::npos) {
    return;
  }
  const std::string_view key = trim(body.substr(0, colon));
  if (key.empty() || key.find_first_of(" \t") != std::string_view::npos) {
    return;  // prose, not a header
  }
  const std::string_view raw_value = body.substr(colon + 1);
  const std::string_view value = trim(raw_value);
  const std::size_t value_column =
      static_cast<std::size_t>(value.empty() ? line.size() + 1
                                             : static_cast<std::size_t>(value.data() - line.data()) + 1);
  const HeaderParser parser(file, line_number, value_column);
  if (key == "format") {
    if (value != kCodesFileFormat) {
      parser.fail("unsupported format " + quoted(value) + ", expected '" + std::string(kCodesFileFormat) + "'");
    }
    out.format = std::string(value);
  } else if (key == "source") {
    out.source = std::string(value);
  } else if (key == "mm_per_px") {
    out.mm_per_px = parser.number(key, value, true);
  } else if (key == "step_mm") {
    out.step_mm = parser.number(key, value, true);
  } else if (key == "start_px") {
    out.start_px = parser.point(key, value);
  } else if (key == "start_mm") {
    out.start_mm = parser.point(key, value);
  } else if (key == "start_machine_mm") {
    out.start_machine_mm = parser.point(key, value);
  } else if (key == "direction") {
    if (value == "cw") {
      out.direction = PathDirection::kClockwise;
    } else if (value == "ccw") {
      out.direction = PathDirection::kCounterClockwise;
    } else {
      parser.fail("expected 'cw' or 'ccw' for 'direction', found " + quoted(value));
    }
  } else if (key == "count") {
    out.count = parser.count(value);
    count_line = line_number;
  } else if (key == "length_mm") {
    out.length_mm = parser.number(key, value, false);
    if (*out.length_mm < 0.0) {
      parser.fail("expected a length >= 0 for 'length_mm', found " + quoted(value));
    }
  } else if (key == "frame") {
    if (value == "field") {
      out.frame = PathFrame::kField;
    } else if (value == "machine") {
      out.frame = PathFrame::kMachine;
    } else {
      parser.fail("expected 'field' or 'machine' for 'frame', found " + quoted(value));
    }
  } else if (key == "registration") {
    out.registration = std::string(value);
  } else if (key == "part_height_mm" || key == "camera_rms_px" || key == "fiducial_rms_px") {
    const double number = parser.number(key, value, false);
    if (number < 0.0) {
      parser.fail("expected a value >= 0 for '" + std::string(key) + "', found " + quoted(value));
    }
    (key == "part_height_mm" ? out.part_height_mm : key == "camera_rms_px" ? out.camera_rms_px : out.fiducial_rms_px) =
        number;
  } else {
    out.other_header.emplace_back(std::string(key), std::string(value));
  }
}

}  // namespace

std::string_view to_string(PathDirection direction) {
  return direction == PathDirection::kClockwise ? "cw" : "ccw";
}

std::string_view to_string(PathFrame frame) { return frame == PathFrame::kField ? "field" : "machine"; }

CodesFileError::CodesFileError(std::string file, std::size_t line, std::size_t column,
                               const std::string& problem)
    : std::runtime_error(location_prefix(file, line, column) + ": " + problem),
      file_(std::move(file)),
      line_(line),
      column_(column),
      problem_(problem) {}

CodesFile parse_codes_file(std::string_view text, std::string_view file_name) {
  const std::string file(file_name);
  CodesFile out;
  if (text.substr(0, 3) == "\xEF\xBB\xBF") {
    text.remove_prefix(3);  // UTF-8 byte order mark from some editors
  }
  std::size_t count_line = 0;
  std::size_t line_number = 0;
  std::size_t position = 0;
  while (position <= text.size()) {
    const std::size_t end = text.find('\n', position);
    const std::string_view line =
        text.substr(position, end == std::string_view::npos ? std::string_view::npos : end - position);
    ++line_number;
    const std::size_t first = line.find_first_not_of(" \t\r");
    if (first != std::string_view::npos && line[first] == '#') {
      if (out.codes.empty()) {
        parse_header_line(line.substr(first), line_number, file, out, count_line);
      }
      // A '#' line after the codes started is a comment; header keys there are not honoured.
    } else {
      std::size_t i = 0;
      while (i < line.size()) {
        if (is_separator(line[i])) {
          ++i;
          continue;
        }
        std::size_t token_end = i;
        while (token_end < line.size() && !is_separator(line[token_end])) {
          ++token_end;
        }
        const std::string_view token = line.substr(i, token_end - i);
        if (token.size() != 1 || token[0] < '0' || token[0] > '8') {
          throw CodesFileError(file, line_number, i + 1,
                               "expected a direction code 0..8, found " + quoted(token));
        }
        out.codes.push_back(direction_code_from_value(static_cast<uint8_t>(token[0] - '0')));
        i = token_end;
      }
    }
    if (end == std::string_view::npos) {
      break;
    }
    position = end + 1;
  }
  if (out.codes.empty()) {
    throw CodesFileError(file, 0, 0, "no direction codes in the file");
  }
  if (out.count && *out.count != out.codes.size()) {
    throw CodesFileError(file, count_line, 0,
                         "header says count " + std::to_string(*out.count) + " but the file holds " +
                             std::to_string(out.codes.size()) + " codes");
  }
  if (out.frame == PathFrame::kMachine && !out.start_machine_mm) {
    throw CodesFileError(file, 0, 0,
                         "header says 'frame: machine' but has no 'start_machine_mm': the codes are on the machine's "
                         "lattice and need their start in machine mm");
  }
  return out;
}

CodesFile read_codes_file(const std::filesystem::path& path) { return read_codes_file(path, nullptr); }

CodesFile read_codes_file(const std::filesystem::path& path, std::string* bytes) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    throw CodesFileError(path.string(), 0, 0, "is a directory, expected a codes file");
  }
  std::FILE* stream = std::fopen(path.c_str(), "rb");
  if (stream == nullptr) {
    throw CodesFileError(path.string(), 0, 0, std::string("cannot open the file: ") + std::strerror(errno));
  }
  std::string text;
  char buffer[65536];
  std::size_t got = 0;
  while ((got = std::fread(buffer, 1, sizeof buffer, stream)) > 0) {
    text.append(buffer, got);
  }
  const bool failed = std::ferror(stream) != 0;
  std::fclose(stream);
  if (failed) {
    throw CodesFileError(path.string(), 0, 0, "cannot read the file");
  }
  if (text.find('\0') != std::string::npos) {
    const std::size_t at = text.find('\0');
    const std::size_t line = 1 + static_cast<std::size_t>(std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(at), '\n'));
    const std::size_t line_start = text.rfind('\n', at);
    const std::size_t column = at - (line_start == std::string::npos ? 0 : line_start + 1) + 1;
    throw CodesFileError(path.string(), line, column, "expected a direction code 0..8, found a NUL byte (binary file?)");
  }
  CodesFile file = parse_codes_file(text, path.string());
  if (bytes != nullptr) *bytes = std::move(text);
  return file;
}

std::string format_codes_file(const CodesFile& file) {
  if (file.codes.empty()) {
    throw std::invalid_argument("a codes file needs at least one code");
  }
  if (file.count && *file.count != file.codes.size()) {
    throw std::invalid_argument("CodesFile::count (" + std::to_string(*file.count) +
                                ") differs from the number of codes (" +
                                std::to_string(file.codes.size()) + ")");
  }
  auto header_safe = [](const std::string& value) {
    if (value.find_first_of("\r\n") != std::string::npos) {
      throw std::invalid_argument("header value holds a line break: " + value);
    }
    return value;
  };
  std::ostringstream out;
  out << "# format: " << kCodesFileFormat << '\n';
  if (file.source) {
    out << "# source: " << header_safe(*file.source) << '\n';
  }
  if (file.mm_per_px) {
    out << "# mm_per_px: " << format_number(*file.mm_per_px) << '\n';
  }
  if (file.step_mm) {
    out << "# step_mm: " << format_number(*file.step_mm) << '\n';
  }
  if (file.start_px) {
    out << "# start_px: " << format_number(file.start_px->x) << ' ' << format_number(file.start_px->y) << '\n';
  }
  if (file.start_mm) {
    out << "# start_mm: " << format_number(file.start_mm->x) << ' ' << format_number(file.start_mm->y) << '\n';
  }
  if (file.start_machine_mm) {
    out << "# start_machine_mm: " << format_number(file.start_machine_mm->x) << ' '
        << format_number(file.start_machine_mm->y) << '\n';
  }
  if (file.direction) {
    out << "# direction: " << to_string(*file.direction) << '\n';
  }
  out << "# count: " << file.codes.size() << '\n';
  if (file.length_mm) {
    out << "# length_mm: " << format_number(*file.length_mm) << '\n';
  }
  if (file.frame) {
    out << "# frame: " << to_string(*file.frame) << '\n';
  }
  if (file.registration) {
    out << "# registration: " << header_safe(*file.registration) << '\n';
  }
  if (file.part_height_mm) {
    out << "# part_height_mm: " << format_number(*file.part_height_mm) << '\n';
  }
  if (file.camera_rms_px) {
    out << "# camera_rms_px: " << format_number(*file.camera_rms_px) << '\n';
  }
  if (file.fiducial_rms_px) {
    out << "# fiducial_rms_px: " << format_number(*file.fiducial_rms_px) << '\n';
  }
  for (const auto& [key, value] : file.other_header) {
    if (key.empty() || key.find_first_of(" \t:\r\n") != std::string::npos) {
      throw std::invalid_argument("bad header key: " + key);
    }
    out << "# " << key << ": " << header_safe(value) << '\n';
  }
  std::string codes;
  codes.reserve(file.codes.size() * 2);
  for (const DirectionCode code : file.codes) {
    codes += static_cast<char>('0' + to_value(code));
    codes += '\n';
  }
  return out.str() + codes;
}

void write_codes_file(const std::filesystem::path& path, const CodesFile& file) {
  write_file_atomically(path, format_codes_file(file));
}

double path_length_mm(const std::vector<DirectionCode>& codes, double step_mm) {
  double length = 0.0;
  for (const DirectionCode code : codes) {
    const StepDelta delta = delta_of(code);
    if (delta.dx != 0 && delta.dy != 0) {
      length += step_mm * std::sqrt(2.0);
    } else if (delta.dx != 0 || delta.dy != 0) {
      length += step_mm;
    }
  }
  return length;
}

}  // namespace autoseal
