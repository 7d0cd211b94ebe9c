// A small G-code interpreter for the tests: what a GRBL controller would do with the programs the
// writer (autoseal/gcode.h) makes, as a list of motions with the valve's state and the modal feed.
#ifndef AUTOSEAL_TESTS_VISION_GCODE_INTERPRETER_H
#define AUTOSEAL_TESTS_VISION_GCODE_INTERPRETER_H

#include <gtest/gtest.h>

#include <cctype>
#include <charconv>
#include <cmath>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "autoseal/codes_file.h"

namespace autoseal::test {

// One motion line of the program as a GRBL controller sees it.
struct Motion {
  int g = -1;                   // 0 or 1: the modal motion mode in force
  PointXY to;                   // the target after the modal X and Y
  bool valve_on = false;        // the valve's state during the move
  std::optional<double> f_word;  // F on this line
  double feed = std::nan("");   // modal feed in force
  std::size_t line = 0;
};

struct Program {
  std::vector<Motion> motions;
  std::vector<std::string> valve_events;  // "on@<motion count>", "off@<motion count>"
  bool units_mm = false;
  bool absolute = false;
  bool ended = false;          // M2 seen
  bool anything_after_end = false;
};

// A small interpreter for what a GRBL program of this kind may hold: () and ; comments; words G0 G1
// G17 G21 G90 G94, X Y F, and the valve's M words (with S, P). Anything else fails the test.
inline Program interpret(const std::string& text, const std::string& valve_on_m, const std::string& valve_off_m) {
  Program program;
  std::optional<int> motion_mode;
  PointXY position{std::nan(""), std::nan("")};
  double feed = std::nan("");
  bool valve = false;
  std::istringstream in(text);
  std::size_t number = 0;
  for (std::string raw; std::getline(in, raw);) {
    ++number;
    std::string line;
    bool comment = false;
    for (const char c : raw) {
      if (c == ';' && !comment) break;
      if (c == '(') comment = true;
      else if (c == ')') comment = false;
      else if (!comment && c != ' ') line += static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
    }
    EXPECT_FALSE(comment) << "line " << number << " opens a comment it does not close: " << raw;
    if (line.empty()) continue;
    if (program.ended) program.anything_after_end = true;
    std::optional<double> x, y, f;
    std::optional<int> m;
    bool has_motion_word = false;
    std::size_t at = 0;
    while (at < line.size()) {
      const char letter = line[at++];
      double value = 0.0;  // from_chars, not stod: "0X40" must read as 0 then X40, not as hex
      const auto parsed = std::from_chars(line.data() + at, line.data() + line.size(), value);
      if (parsed.ec != std::errc()) {
        ADD_FAILURE() << "word " << letter << " without a number on line " << number;
        break;
      }
      at = static_cast<std::size_t>(parsed.ptr - line.data());
      switch (letter) {
        case 'G': {
          const int g = static_cast<int>(value);
          EXPECT_EQ(g, value) << raw;
          if (g == 0 || g == 1) {
            motion_mode = g;
            has_motion_word = true;
          } else if (g == 21) {
            program.units_mm = true;
          } else if (g == 90) {
            program.absolute = true;
          } else if (g != 17 && g != 94) {
            ADD_FAILURE() << "unexpected G" << g << " on line " << number;
          }
          break;
        }
        case 'X': x = value; break;
        case 'Y': y = value; break;
        case 'F': f = value; break;
        case 'M': m = static_cast<int>(value); break;
        case 'S':
        case 'P': EXPECT_TRUE(m.has_value()) << "S/P without an M word: " << raw; break;
        default: ADD_FAILURE() << "unexpected word " << letter << " on line " << number;
      }
    }
    if (f) feed = *f;
    if (m) {
      const std::string word = "M" + std::to_string(*m);
      const std::string when = "@" + std::to_string(program.motions.size());
      if (word == valve_on_m) {
        valve = true;
        program.valve_events.push_back("on" + when);
      } else if (word == valve_off_m) {
        valve = false;
        program.valve_events.push_back("off" + when);
      } else if (*m == 2) {
        program.ended = true;
      } else {
        ADD_FAILURE() << "unexpected " << word << " on line " << number;
      }
    }
    if (x || y) {
      EXPECT_TRUE(motion_mode.has_value()) << "a move before any G0/G1: " << raw;
      EXPECT_TRUE(program.units_mm && program.absolute) << "a move before G21 G90: " << raw;
      if (x) position.x = *x;
      if (y) position.y = *y;
      program.motions.push_back({motion_mode.value_or(-1), position, valve, f, feed, number});
    } else {
      EXPECT_FALSE(has_motion_word) << "G0/G1 without a target: " << raw;
    }
  }
  return program;
}

}  // namespace autoseal::test

#endif  // AUTOSEAL_TESTS_VISION_GCODE_INTERPRETER_H
