// The G-code writer (gcode.h): merging runs of equal codes, valve commands, feed range, the program's
// shape and its line limits.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "autoseal/gcode.h"
#include "gcode_interpreter.h"

namespace {

using autoseal::DirectionCode;
using autoseal::PointXY;

std::vector<DirectionCode> codes_of(const std::string& digits) {
  std::vector<DirectionCode> codes;
  for (const char c : digits) codes.push_back(autoseal::direction_code_from_value(static_cast<uint8_t>(c - '0')));
  return codes;
}

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

// Reference: every lattice point visited, then the points where the path does not go straight on
// (same direction before and after) kept. Independent of the writer's run bookkeeping.
std::vector<PointXY> corners_of(PointXY start, double step, const std::vector<DirectionCode>& codes) {
  struct Step {
    int i, j, dx, dy;
  };
  std::vector<Step> visited;
  int i = 0;
  int j = 0;
  for (const DirectionCode code : codes) {
    const auto d = autoseal::delta_of(code);
    if (d.dx == 0 && d.dy == 0) continue;
    i += d.dx;
    j += d.dy;
    visited.push_back({i, j, d.dx, d.dy});
  }
  std::vector<PointXY> points{start};
  for (std::size_t k = 0; k < visited.size(); ++k) {
    const bool straight_on = k + 1 < visited.size() && visited[k + 1].dx == visited[k].dx && visited[k + 1].dy == visited[k].dy;
    if (!straight_on) points.push_back({start.x + visited[k].i * step, start.y + visited[k].j * step});
  }
  return points;
}

struct MergeCase {
  const char* name;
  std::string codes;
  std::vector<PointXY> expected;  // start (0, 0), step 1
};

TEST(GcodeMerge, EdgeCasesTable) {
  const std::vector<MergeCase> cases = {
      {"single code", "4", {{0, 0}, {1, 0}}},
      {"single diagonal", "7", {{0, 0}, {-1, -1}}},
      {"all equal codes", "2222222222", {{0, 0}, {0, 10}}},
      {"alternating codes", "4242", {{0, 0}, {1, 0}, {1, 1}, {2, 1}, {2, 2}}},
      {"alternating diagonals", "3535", {{0, 0}, {1, 1}, {2, 0}, {3, 1}, {4, 0}}},
      {"reversal is not collinear-merged", "4488", {{0, 0}, {2, 0}, {0, 0}}},
      {"stop codes are no move and do not end a run", "40404", {{0, 0}, {3, 0}}},
      {"leading and trailing stops", "00400", {{0, 0}, {1, 0}}},
      {"closed square, runs across the start are not joined", "22446688", {{0, 0}, {0, 2}, {2, 2}, {2, 0}, {0, 0}}},
      {"square starting mid-side", "2446688222",
       {{0, 0}, {0, 1}, {2, 1}, {2, -1}, {0, -1}, {0, 2}}},
      {"one step then a run", "1222", {{0, 0}, {-1, 1}, {-1, 4}}},
  };
  for (const MergeCase& c : cases) {
    const std::vector<PointXY> got = autoseal::merged_path_points({0, 0}, 1.0, codes_of(c.codes));
    EXPECT_EQ(got, c.expected) << c.name;
    EXPECT_EQ(got, corners_of({0, 0}, 1.0, codes_of(c.codes))) << c.name;
  }
  EXPECT_EQ(autoseal::merged_path_points({5, -7}, 1.0, {}), (std::vector<PointXY>{{5, -7}}));
  EXPECT_EQ(autoseal::merged_path_points({5, -7}, 1.0, codes_of("000")), (std::vector<PointXY>{{5, -7}}));
}

// Random code sequences (fixed seeds): the writer's points are the reference's, each move is a whole
// number of steps along one direction code, and consecutive moves never share a direction.
TEST(GcodeMerge, RandomSequencesMatchTheReference) {
  for (unsigned seed = 1; seed <= 400; ++seed) {
    std::mt19937 random(seed);
    const int length = std::uniform_int_distribution<int>(1, 60)(random);
    const int alphabet = seed % 4 == 0 ? 2 : 8;  // few distinct codes: long runs
    std::string digits;
    for (int k = 0; k < length; ++k) {
      const int value = std::uniform_int_distribution<int>(seed % 5 == 0 ? 0 : 1, alphabet)(random);
      digits += static_cast<char>('0' + value);
    }
    const PointXY start{17.5, -87.5};
    const double step = 1.25;
    const std::vector<PointXY> got = autoseal::merged_path_points(start, step, codes_of(digits));
    ASSERT_EQ(got, corners_of(start, step, codes_of(digits))) << digits;
    int previous_dx = 0;
    int previous_dy = 0;
    for (std::size_t k = 1; k < got.size(); ++k) {
      const double ux = (got[k].x - got[k - 1].x) / step;
      const double uy = (got[k].y - got[k - 1].y) / step;
      ASSERT_EQ(ux, std::round(ux)) << digits;
      ASSERT_EQ(uy, std::round(uy)) << digits;
      ASSERT_TRUE(ux == 0 || uy == 0 || std::abs(ux) == std::abs(uy)) << digits << " move " << k;
      const int dx = (ux > 0) - (ux < 0);
      const int dy = (uy > 0) - (uy < 0);
      ASSERT_FALSE(dx == previous_dx && dy == previous_dy) << digits << " move " << k << " continues the last";
      previous_dx = dx;
      previous_dy = dy;
    }
  }
}

// The same random sequences through the whole writer and back through the interpreter: one G0 to the
// start with the valve off, then G1 to each reference point (to 3 decimals) with the valve on.
TEST(GcodeMerge, RandomProgramsParseBackToTheReferencePoints) {
  for (unsigned seed = 1; seed <= 200; ++seed) {
    std::mt19937 random(seed);
    autoseal::GcodeJob job;
    job.start_mm = {std::uniform_int_distribution<int>(0, 320)(random) * 1.25,
                    -std::uniform_int_distribution<int>(0, 240)(random) * 1.25};
    job.step_mm = seed % 3 == 0 ? 0.3 : 1.25;
    std::string digits;
    const int length = std::uniform_int_distribution<int>(1, 80)(random);
    for (int k = 0; k < length; ++k) digits += static_cast<char>('0' + std::uniform_int_distribution<int>(1, seed % 2 ? 3 : 8)(random));
    job.codes = codes_of(digits);
    autoseal::GcodeOptions options;
    options.feed_mm_per_min = 700;
    const autoseal::test::Program program = autoseal::test::interpret(autoseal::format_gcode(job, options), "M8", "M9");
    const std::vector<PointXY> expected = corners_of(job.start_mm, job.step_mm, job.codes);
    ASSERT_EQ(program.motions.size(), expected.size()) << digits;
    for (std::size_t k = 0; k < expected.size(); ++k) {
      const autoseal::test::Motion& m = program.motions[k];
      ASSERT_EQ(m.g, k == 0 ? 0 : 1) << digits;
      ASSERT_EQ(m.valve_on, k != 0) << digits;
      ASSERT_EQ(m.to.x, std::round(expected[k].x * 1000) / 1000) << digits << " point " << k;
      ASSERT_EQ(m.to.y, std::round(expected[k].y * 1000) / 1000) << digits << " point " << k;
      if (k > 0) {
        ASSERT_EQ(m.feed, 700.0);
      }
    }
    ASSERT_EQ(program.valve_events, (std::vector<std::string>{"off@0", "on@1", "off@" + std::to_string(expected.size())}));
    ASSERT_TRUE(program.ended && !program.anything_after_end);
  }
}

TEST(GcodeValve, KnownFormsAreAcceptedAndNormalised) {
  EXPECT_EQ(autoseal::parse_valve_command("M8", "--valve-on"), "M8");
  EXPECT_EQ(autoseal::parse_valve_command("m7", "--valve-on"), "M7");
  EXPECT_EQ(autoseal::parse_valve_command("M9", "--valve-off"), "M9");
  EXPECT_EQ(autoseal::parse_valve_command("M3 S1000", "--valve-on"), "M3 S1000");
  EXPECT_EQ(autoseal::parse_valve_command("m3s1000", "--valve-on"), "M3 S1000");
  EXPECT_EQ(autoseal::parse_valve_command("  M3   S1000 ", "--valve-on"), "M3 S1000");
  EXPECT_EQ(autoseal::parse_valve_command("M5", "--valve-off"), "M5");
  EXPECT_EQ(autoseal::parse_valve_command("M106 S255", "--valve-on"), "M106 S255");
  EXPECT_EQ(autoseal::parse_valve_command("M107", "--valve-off"), "M107");
  EXPECT_EQ(autoseal::parse_valve_command("M64 P0", "--valve-on"), "M64 P0");
  EXPECT_EQ(autoseal::parse_valve_command("M3 S0.5 P2", "--valve-on"), "M3 S0.5 P2");
}

TEST(GcodeValve, AnythingElseIsRefusedNamingTheOption) {
  for (const char* bad : {"", " ", "G1", "S1000", "M", "M-3", "M8 X10", "M8;", "M8 (on)", "M8 M9", "M3 S", "M3 S-1",
                          "M3 S1 S2", "M3 Q1", "M8.5", "M1000", "M8\n", "M3 S123456789", "8", "%"}) {
    try {
      autoseal::parse_valve_command(bad, "--valve-on");
      ADD_FAILURE() << "accepted '" << bad << "'";
    } catch (const autoseal::GcodeOptionError& error) {
      EXPECT_NE(std::string(error.what()).find("--valve-on"), std::string::npos) << error.what();
    }
  }
  for (const char* flow : {"M0", "M1", "M2", "M6", "M30", "M60", "M98", "M99", "m02"}) {
    EXPECT_THROW(autoseal::parse_valve_command(flow, "--valve-off"), autoseal::GcodeOptionError) << flow;
  }
}

TEST(GcodeOptions, FeedRangeAndDistinctValveWords) {
  autoseal::GcodeOptions options;
  for (const double feed : {1.0, 1200.0, 20000.0, 333.3}) {
    options.feed_mm_per_min = feed;
    EXPECT_NO_THROW(autoseal::validate_gcode_options(options)) << feed;
  }
  for (const double feed : {0.0, 0.99, -5.0, 20000.5, 1e9, std::nan(""), HUGE_VAL}) {
    options.feed_mm_per_min = feed;
    try {
      autoseal::validate_gcode_options(options);
      ADD_FAILURE() << "accepted feed " << feed;
    } catch (const autoseal::GcodeOptionError& error) {
      EXPECT_NE(std::string(error.what()).find("--feed must be between 1 and 20000 mm/min"), std::string::npos) << error.what();
    }
  }
  options.feed_mm_per_min = 600;
  options.valve_on = "M3 S1000";
  options.valve_off = "M3 S0";  // the same M word: the valve would never close
  EXPECT_THROW(autoseal::validate_gcode_options(options), autoseal::GcodeOptionError);
  options.valve_off = "M5";
  EXPECT_NO_THROW(autoseal::validate_gcode_options(options));
  options.valve_off = "M30";
  EXPECT_THROW(autoseal::validate_gcode_options(options), autoseal::GcodeOptionError);
}

TEST(GcodeNumbers, ThreeDecimalsNeverNegativeZero) {
  EXPECT_EQ(autoseal::format_gcode_mm(0.0), "0.000");
  EXPECT_EQ(autoseal::format_gcode_mm(-0.0), "0.000");
  EXPECT_EQ(autoseal::format_gcode_mm(-0.0004), "0.000");
  EXPECT_EQ(autoseal::format_gcode_mm(17.5), "17.500");
  EXPECT_EQ(autoseal::format_gcode_mm(-193.75), "-193.750");
  EXPECT_EQ(autoseal::format_gcode_mm(-0.0006), "-0.001");
  EXPECT_EQ(autoseal::format_gcode_mm(399.9996), "400.000");
  EXPECT_EQ(autoseal::format_gcode_mm(1.0 / 3.0), "0.333");
}

autoseal::GcodeJob square_job() {
  autoseal::GcodeJob job;
  job.source = "part.jpg";
  job.start_mm = {10.0, -20.0};
  job.step_mm = 1.25;
  job.direction = autoseal::PathDirection::kClockwise;
  job.codes = codes_of("2244668");  // up 2, right 2, down 2, left 1
  return job;
}

TEST(GcodeProgram, ShapeOfTheProgram) {
  autoseal::GcodeOptions options;
  options.feed_mm_per_min = 1500;
  const std::vector<std::string> lines = lines_of(autoseal::format_gcode(square_job(), options));
  std::vector<std::string> body;
  std::vector<std::string> comments;
  for (const std::string& line : lines) (line.front() == '(' ? comments : body).push_back(line);
  const std::vector<std::string> expected = {
      "G17 G21 G90 G94", "M9", "G0 X10.000 Y-20.000", "M8",
      "G1 X10.000 Y-17.500 F1500", "G1 X12.500 Y-17.500", "G1 X12.500 Y-20.000", "G1 X11.250 Y-20.000",
      "M9", "M2"};
  EXPECT_EQ(body, expected);
  // The comments come first and say what, from which photo, units, frame and valve.
  ASSERT_GE(lines.size(), comments.size());
  for (std::size_t k = 0; k < comments.size(); ++k) EXPECT_EQ(lines[k].front(), '(') << lines[k];
  std::string all;
  for (const std::string& c : comments) all += c + "\n";
  for (const char* fragment : {"GRBL", "photo: part.jpg", "mm", "absolute", "1500 mm/min", "frame: field mm",
                               "top-left corner", "Y up", "Z is never moved", "7 steps of 1.25 mm in 4 moves",
                               "cw", "on M8, off M9"}) {
    EXPECT_NE(all.find(fragment), std::string::npos) << fragment << "\n" << all;
  }
}

TEST(GcodeProgram, OptionsChangeTheValveWordsAndThePlaneLine) {
  autoseal::GcodeOptions options;
  options.feed_mm_per_min = 250.5;
  options.valve_on = "m3 s1000";
  options.valve_off = "M5";
  options.select_xy_plane = false;
  autoseal::GcodeJob job = square_job();
  job.frame = autoseal::GcodeFrame::kMachine;
  const std::string text = autoseal::format_gcode(job, options);
  EXPECT_NE(text.find("\nG21 G90 G94\nM5\nG0 X10.000 Y-20.000\nM3 S1000\nG1 X10.000 Y-17.500 F250.5\n"), std::string::npos)
      << text;
  EXPECT_EQ(text.find("G17"), std::string::npos);
  EXPECT_NE(text.find("\nM5\nM2\n"), std::string::npos) << text;
  EXPECT_NE(text.find("frame: machine mm"), std::string::npos) << text;
}

TEST(GcodeProgram, CommentsCannotBreakOutAndLinesFitGrbl) {
  autoseal::GcodeOptions options;
  options.feed_mm_per_min = 1000;
  autoseal::GcodeJob job = square_job();
  job.source = "evil) G0 X999 (; M8\n\xc3\xa9" + std::string(200, 'x') + ".jpg";
  const std::vector<std::string> lines = lines_of(autoseal::format_gcode(job, options));
  for (const std::string& line : lines) {
    EXPECT_LE(line.size(), 80u) << line;
    for (const char c : line) EXPECT_TRUE(c >= 0x20 && c < 0x7f) << line;
    if (line.front() == '(') {
      EXPECT_EQ(line.find(')'), line.size() - 1) << line;
      EXPECT_EQ(line.find('(', 1), std::string::npos) << line;
      EXPECT_EQ(line.find(';'), std::string::npos) << line;
    }
  }
  std::size_t g0 = 0;
  for (const std::string& line : lines) g0 += line.rfind("G0 ", 0) == 0 ? 1u : 0u;
  EXPECT_EQ(g0, 1u);
}

TEST(GcodeProgram, RefusesAPathWithoutMovesAndBadOptions) {
  autoseal::GcodeOptions options;
  options.feed_mm_per_min = 1000;
  autoseal::GcodeJob job = square_job();
  job.codes = codes_of("000");
  EXPECT_THROW(autoseal::format_gcode(job, options), std::invalid_argument);
  job = square_job();
  job.step_mm = 0;
  EXPECT_THROW(autoseal::format_gcode(job, options), std::invalid_argument);
  options.feed_mm_per_min = 0;
  EXPECT_THROW(autoseal::format_gcode(square_job(), options), autoseal::GcodeOptionError);
}

TEST(GcodeProgram, JobOfACodesFileUsesItsStartStepAndCodes) {
  autoseal::CodesFile file = autoseal::parse_codes_file("# source: a.jpg\n# step_mm: 0.5\n# start_mm: 3 -4\n4\n4\n2\n", "t");
  const autoseal::GcodeJob job = autoseal::gcode_job_for(file);
  EXPECT_EQ(job.source, "a.jpg");
  EXPECT_EQ(job.start_mm, (PointXY{3, -4}));
  EXPECT_EQ(job.step_mm, 0.5);
  EXPECT_EQ(job.codes, codes_of("442"));
  EXPECT_EQ(job.frame, autoseal::GcodeFrame::kField);
  EXPECT_THROW(autoseal::gcode_job_for(autoseal::parse_codes_file("4 4 2", "bare")), std::invalid_argument);
}

TEST(GcodeProgram, OnTheMachinesLatticeTheJobStartsAtStartMachineMm) {
  const autoseal::CodesFile file = autoseal::parse_codes_file(
      "# step_mm: 1.25\n# start_mm: 12.3 -45.6\n# start_machine_mm: 60 310\n# frame: machine\n4\n2\n", "t");
  const autoseal::GcodeJob job = autoseal::gcode_job_for(file);
  EXPECT_EQ(job.frame, autoseal::GcodeFrame::kMachine);
  EXPECT_EQ(job.start_mm, (PointXY{60, 310}));
}

}  // namespace
