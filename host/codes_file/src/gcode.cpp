#include "autoseal/gcode.h"

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>

namespace autoseal {

namespace {

constexpr std::size_t kMaxLineLength = 80;  // GRBL 1.1's LINE_BUFFER_SIZE

std::string quoted(std::string_view text) {
  std::string out = "'";
  for (const char c : text) {
    const auto byte = static_cast<unsigned char>(c);
    out += (byte < 0x20 || byte >= 0x7f) ? '?' : c;
  }
  return out + "'";
}

bool is_digit(char c) { return c >= '0' && c <= '9'; }

char upper(char c) { return (c >= 'a' && c <= 'z') ? static_cast<char>(c - 'a' + 'A') : c; }

// Printable ASCII without comment delimiters, so the text cannot end a comment early (';' too: some
// senders strip `;...` before they look at parentheses).
std::string comment_text(std::string_view text) {
  std::string out;
  for (const char c : text) {
    const auto byte = static_cast<unsigned char>(c);
    out += (byte < 0x20 || byte >= 0x7f || c == '(' || c == ')' || c == ';') ? '_' : c;
  }
  return out;
}

// "(text)", shortened with "..." to fit the line buffer.
std::string comment_line(std::string_view text) {
  std::string body = comment_text(text);
  if (body.size() + 2 > kMaxLineLength) {
    body = body.substr(0, kMaxLineLength - 5) + "...";
  }
  return "(" + body + ")\n";
}

// Up to 3 decimals, trailing zeros dropped: 1200, 1234.5, 0.125.
std::string format_plain(double value) {
  std::string text = format_gcode_mm(value);
  while (text.back() == '0') text.pop_back();
  if (text.back() == '.') text.pop_back();
  return text;
}

std::string format_length(double mm) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.1f", mm);
  return buffer;
}

}  // namespace

std::string parse_valve_command(std::string_view text, std::string_view option) {
  const std::string expected = std::string(option) +
                               " expects an M word with optional S and P words (e.g. M8, M7, M3 S1000, "
                               "M106 S255), found " +
                               quoted(text);
  struct Word {
    char letter;
    std::string number;
  };
  std::vector<Word> words;
  std::size_t at = 0;
  while (at < text.size()) {
    if (text[at] == ' ' || text[at] == '\t') {
      ++at;
      continue;
    }
    const char letter = upper(text[at]);
    if (letter < 'A' || letter > 'Z') throw GcodeOptionError(expected);
    ++at;
    std::string number;
    bool point = false;
    while (at < text.size() && (is_digit(text[at]) || (text[at] == '.' && !point))) {
      point = point || text[at] == '.';
      number += text[at++];
    }
    if (number.empty() || number == "." || number.size() > 8) throw GcodeOptionError(expected);
    words.push_back({letter, number});
  }
  if (words.empty() || words.front().letter != 'M' || words.size() > 3) throw GcodeOptionError(expected);
  const std::string& m = words.front().number;
  if (m.find('.') != std::string::npos || m.size() > 3) {
    throw GcodeOptionError(std::string(option) + ": the M word needs a whole number of at most 3 digits, found " +
                           quoted(text));
  }
  const int code = std::atoi(m.c_str());
  for (const int flow : {0, 1, 2, 6, 30, 60, 98, 99}) {
    if (code == flow) {
      throw GcodeOptionError(std::string(option) + ": M" + std::to_string(code) +
                             " stops, ends or pauses the program (or changes the tool); it cannot switch a valve");
    }
  }
  std::string normalised = "M" + std::to_string(code);
  bool seen_s = false;
  bool seen_p = false;
  for (std::size_t i = 1; i < words.size(); ++i) {
    bool& seen = words[i].letter == 'S' ? seen_s : seen_p;
    if ((words[i].letter != 'S' && words[i].letter != 'P') || seen) throw GcodeOptionError(expected);
    seen = true;
    normalised += std::string(" ") + words[i].letter + words[i].number;
  }
  return normalised;
}

void validate_gcode_options(const GcodeOptions& options) {
  if (!std::isfinite(options.feed_mm_per_min) || options.feed_mm_per_min < kMinGcodeFeedMmPerMin ||
      options.feed_mm_per_min > kMaxGcodeFeedMmPerMin) {
    throw GcodeOptionError("--feed must be between " + format_plain(kMinGcodeFeedMmPerMin) + " and " +
                           format_plain(kMaxGcodeFeedMmPerMin) + " mm/min");
  }
  const std::string on = parse_valve_command(options.valve_on, "--valve-on");
  const std::string off = parse_valve_command(options.valve_off, "--valve-off");
  if (on.substr(0, on.find(' ')) == off.substr(0, off.find(' '))) {
    throw GcodeOptionError("--valve-on and --valve-off must be different M words, both are " +
                           on.substr(0, on.find(' ')));
  }
}

GcodeJob gcode_job_for(const CodesFile& file) {
  // On the machine's lattice (frame: machine) the codes step along the machine's axes from
  // start_machine_mm; start_mm is then the same point in the field frame, not where they integrate.
  const bool machine = file.frame == PathFrame::kMachine;
  const std::optional<PointXY>& start = machine ? file.start_machine_mm : file.start_mm;
  if (!start || !file.step_mm) {
    throw std::invalid_argument(machine ? "G-code needs the codes file's start_machine_mm and step_mm headers"
                                        : "G-code needs the codes file's start_mm and step_mm headers");
  }
  GcodeJob job;
  job.source = file.source.value_or("");
  job.frame = machine ? GcodeFrame::kMachine : GcodeFrame::kField;
  job.start_mm = *start;
  job.step_mm = *file.step_mm;
  job.direction = file.direction;
  job.codes = file.codes;
  return job;
}

std::vector<PointXY> merged_path_points(PointXY start_mm, double step_mm, const std::vector<DirectionCode>& codes) {
  std::vector<PointXY> points{start_mm};
  std::int64_t i = 0;
  std::int64_t j = 0;
  std::optional<DirectionCode> run;
  for (const DirectionCode code : codes) {
    if (code == DirectionCode::kStop) continue;
    const StepDelta delta = delta_of(code);
    i += delta.dx;
    j += delta.dy;
    const PointXY here{start_mm.x + static_cast<double>(i) * step_mm, start_mm.y + static_cast<double>(j) * step_mm};
    if (run == code) {
      points.back() = here;
    } else {
      points.push_back(here);
      run = code;
    }
  }
  return points;
}

std::string format_gcode_mm(double mm) {
  const long long thousandths = std::llround(mm * 1000.0);
  const unsigned long long magnitude = static_cast<unsigned long long>(thousandths < 0 ? -thousandths : thousandths);
  char buffer[48];
  std::snprintf(buffer, sizeof buffer, "%s%llu.%03llu", thousandths < 0 ? "-" : "", magnitude / 1000, magnitude % 1000);
  return buffer;
}

std::string format_gcode(const GcodeJob& job, const GcodeOptions& options) {
  validate_gcode_options(options);
  if (!std::isfinite(job.step_mm) || job.step_mm <= 0.0) {
    throw std::invalid_argument("G-code needs a positive step_mm");
  }
  const std::vector<PointXY> points = merged_path_points(job.start_mm, job.step_mm, job.codes);
  if (points.size() < 2) {
    throw std::invalid_argument("G-code needs a path with at least one move (all codes are 0)");
  }
  const std::string on = parse_valve_command(options.valve_on, "--valve-on");
  const std::string off = parse_valve_command(options.valve_off, "--valve-off");
  std::size_t moves = 0;
  for (const DirectionCode code : job.codes) moves += code != DirectionCode::kStop ? 1 : 0;

  std::string out;
  out += comment_line("autoseal sealpath: a seal path for a GRBL dispensing table");
  out += comment_line("photo: " + (job.source.empty() ? std::string("unknown") : job.source));
  out += comment_line("units: mm, absolute coordinates, G1 feed " + format_plain(options.feed_mm_per_min) + " mm/min");
  if (job.frame == GcodeFrame::kField) {
    out += comment_line("frame: field mm, origin the field's top-left corner, X right, Y up");
    out += comment_line("set work zero X0 Y0 with the nozzle over that corner");
  } else {
    out += comment_line("frame: machine mm, from machine zero, X and Y along the travel");
    out += comment_line("work zero X0 Y0 must be the machine zero");
  }
  out += comment_line("Z is never moved: set the nozzle height before you start");
  std::string path = "path: " + std::to_string(moves) + " steps of " + format_plain(job.step_mm) + " mm in " +
                     std::to_string(points.size() - 1) + " moves, " +
                     format_length(path_length_mm(job.codes, job.step_mm)) + " mm";
  if (job.direction) path += ", " + std::string(to_string(*job.direction));
  out += comment_line(path);
  out += comment_line("valve: on " + on + ", off " + off);
  out += options.select_xy_plane ? "G17 G21 G90 G94\n" : "G21 G90 G94\n";
  out += off + "\n";
  out += "G0 X" + format_gcode_mm(points.front().x) + " Y" + format_gcode_mm(points.front().y) + "\n";
  out += on + "\n";
  for (std::size_t k = 1; k < points.size(); ++k) {
    out += "G1 X" + format_gcode_mm(points[k].x) + " Y" + format_gcode_mm(points[k].y);
    if (k == 1) out += " F" + format_plain(options.feed_mm_per_min);
    out += "\n";
  }
  out += off + "\n";
  out += "M2\n";
  return out;
}

}  // namespace autoseal
