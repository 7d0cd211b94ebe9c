// sealpath --gcode on the bundled sample photo: the G-code, parsed back by a small modal interpreter,
// goes through exactly the codes file's points with the valve on only while it moves along the path.
#include <gtest/gtest.h>

#include "autoseal/testing/program_dir.h"

#include <charconv>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <sys/wait.h>
#include <unistd.h>
#include <vector>

#include "autoseal/codes_file.h"
#include "gcode_interpreter.h"

namespace {

namespace fs = std::filesystem;
using autoseal::PointXY;
using autoseal::test::interpret;
using autoseal::test::Motion;
using autoseal::test::Program;

// The codes file's path: start + cumulative steps; a point inside a run of the same code is dropped.
std::vector<PointXY> codes_file_corners(const autoseal::CodesFile& file) {
  std::vector<PointXY> points{*file.start_mm};
  int i = 0;
  int j = 0;
  for (std::size_t k = 0; k < file.codes.size(); ++k) {
    const auto d = autoseal::delta_of(file.codes[k]);
    i += d.dx;
    j += d.dy;
    if (k + 1 < file.codes.size() && file.codes[k + 1] == file.codes[k]) continue;
    points.push_back({file.start_mm->x + i * *file.step_mm, file.start_mm->y + j * *file.step_mm});
  }
  return points;
}

double to_thousandths(double mm) { return std::round(mm * 1000.0) / 1000.0; }

class SealpathGcode : public ::testing::Test {
 protected:
  int run(const std::string& args) { return folder_.run(SEALPATH_EXE, args); }
  std::string read(const std::string& name) { return folder_.read(name); }
  std::string p(const std::string& name) { return (dir_ / name).string(); }
  static std::string sample() { return SAMPLE_PHOTO; }
  void expect_one_line_error(const std::string& fragment) {
    const std::string err = read("stderr");
    EXPECT_NE(err.find(fragment), std::string::npos) << err;
    EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
  }

  autoseal::testing::ProgramDir folder_{"sealpath_gcode"};
  fs::path dir_ = folder_.path();
};

TEST_F(SealpathGcode, ParsedBackItIsTheCodesFilesPathWithTheValveOnlyOnAlongIt) {
  ASSERT_EQ(run(sample() + " -o " + p("codes.txt") + " --gcode " + p("path.nc") + " --feed 1200"), 0) << read("stderr");
  EXPECT_NE(read("stdout").find(p("path.nc")), std::string::npos) << read("stdout");
  const autoseal::CodesFile codes = autoseal::read_codes_file(dir_ / "codes.txt");
  ASSERT_TRUE(codes.start_mm && codes.step_mm);
  ASSERT_GT(codes.codes.size(), 500u);
  const std::vector<PointXY> corners = codes_file_corners(codes);
  ASSERT_GT(corners.size(), 20u);
  ASSERT_LT(corners.size(), codes.codes.size());  // the sample has straight runs to merge

  const Program program = interpret(read("path.nc"), "M8", "M9");
  ASSERT_FALSE(program.motions.empty());
  EXPECT_TRUE(program.ended);
  EXPECT_FALSE(program.anything_after_end);

  // One travel, to the start, with the valve off; then only G1, all with the valve on.
  const Motion& travel = program.motions.front();
  EXPECT_EQ(travel.g, 0);
  EXPECT_FALSE(travel.valve_on);
  EXPECT_EQ(travel.to.x, to_thousandths(codes.start_mm->x));
  EXPECT_EQ(travel.to.y, to_thousandths(codes.start_mm->y));
  for (std::size_t k = 1; k < program.motions.size(); ++k) {
    const Motion& move = program.motions[k];
    ASSERT_EQ(move.g, 1) << "line " << move.line;
    ASSERT_TRUE(move.valve_on) << "line " << move.line;
    ASSERT_EQ(move.feed, 1200.0) << "line " << move.line;
    ASSERT_EQ(move.f_word.has_value(), k == 1) << "F only on the first G1, line " << move.line;
  }
  for (const Motion& move : program.motions) {
    if (!move.valve_on) {
      EXPECT_EQ(move.g, 0) << "a G1 with the valve off, line " << move.line;
    }
  }
  // The valve: off before the travel, on after it and before the first G1, off after the last G1.
  const std::vector<std::string> valve = {"off@0", "on@1", "off@" + std::to_string(program.motions.size())};
  EXPECT_EQ(program.valve_events, valve);

  // The G1 targets are exactly the codes file's corner points, in order, back to the start.
  ASSERT_EQ(program.motions.size(), corners.size());
  for (std::size_t k = 0; k < corners.size(); ++k) {
    ASSERT_EQ(program.motions[k].to.x, to_thousandths(corners[k].x)) << "point " << k;
    ASSERT_EQ(program.motions[k].to.y, to_thousandths(corners[k].y)) << "point " << k;
  }
  EXPECT_EQ(program.motions.back().to.x, travel.to.x);
  EXPECT_EQ(program.motions.back().to.y, travel.to.y);
  // Field frame, Y up, no flip: every point is inside the 400 x 300 mm field (y <= 0).
  for (const Motion& move : program.motions) {
    EXPECT_TRUE(move.to.x > 0 && move.to.x < 400 && move.to.y < 0 && move.to.y > -300) << "line " << move.line;
  }
}

TEST_F(SealpathGcode, GcodeAloneIsTheSameProgramAndWritesNoCodesFile) {
  ASSERT_EQ(run(sample() + " -o " + p("codes.txt") + " --gcode " + p("both.nc") + " --feed 900"), 0) << read("stderr");
  ASSERT_EQ(run(sample() + " --gcode " + p("alone.nc") + " --feed 900"), 0) << read("stderr");
  EXPECT_FALSE(fs::exists(dir_ / "codes.txt.tmp"));
  EXPECT_EQ(read("alone.nc"), read("both.nc"));
  EXPECT_NE(read("alone.nc").find("(photo: engine_block.jpg)"), std::string::npos);
  std::size_t files = 0;
  for (const auto& entry : fs::directory_iterator(dir_)) files += entry.path().extension() == ".txt" ? 1u : 0u;
  EXPECT_EQ(files, 1u);  // only the first run's codes.txt
}

// docs/vision.md shows the sample's program (head and tail, "..." between): it is what sealpath writes.
TEST_F(SealpathGcode, TheDocsExampleIsTheSamplesProgram) {
  ASSERT_EQ(run(sample() + " --gcode " + p("sample.nc") + " --feed 1200"), 0) << read("stderr");
  std::ifstream docs(DOCS_VISION_MD);
  ASSERT_TRUE(docs.good()) << DOCS_VISION_MD;
  std::vector<std::string> head;
  std::vector<std::string> tail;
  bool in_example = false;
  bool after_gap = false;
  for (std::string line; std::getline(docs, line);) {
    if (!in_example && line.rfind("(autoseal sealpath:", 0) == 0) in_example = true;
    if (!in_example) continue;
    if (line == "```") break;
    if (line == "...") {
      after_gap = true;
    } else {
      (after_gap ? tail : head).push_back(line);
    }
  }
  ASSERT_GT(head.size(), 10u);
  ASSERT_FALSE(tail.empty());
  std::vector<std::string> program;
  std::istringstream in(read("sample.nc"));
  for (std::string line; std::getline(in, line);) program.push_back(line);
  ASSERT_GT(program.size(), head.size() + tail.size());
  EXPECT_EQ(std::vector<std::string>(program.begin(), program.begin() + static_cast<long>(head.size())), head);
  EXPECT_EQ(std::vector<std::string>(program.end() - static_cast<long>(tail.size()), program.end()), tail);
}

TEST_F(SealpathGcode, ValveWordsAreSelectable) {
  ASSERT_EQ(run(sample() + " --gcode " + p("spindle.nc") + " --feed 600 --valve-on 'm3 s1000' --valve-off M5"), 0)
      << read("stderr");
  const std::string text = read("spindle.nc");
  EXPECT_NE(text.find("\nM3 S1000\nG1 "), std::string::npos);
  EXPECT_EQ(text.find("M8"), std::string::npos);
  const Program program = interpret(text, "M3", "M5");
  EXPECT_EQ(program.valve_events.front(), "off@0");
  EXPECT_EQ(program.valve_events.back(), "off@" + std::to_string(program.motions.size()));
  ASSERT_EQ(run(sample() + " --gcode " + p("fan.nc") + " --feed 600 --valve-on 'M106 S255' --valve-off M107"), 0)
      << read("stderr");
  EXPECT_NE(read("fan.nc").find("\nM106 S255\nG1 "), std::string::npos);
}

TEST_F(SealpathGcode, BadGcodeOptionsExit2AndWriteNothing) {
  const std::string base = sample() + " -o " + p("codes.txt") + " --gcode " + p("path.nc");
  struct Case {
    std::string args;
    std::string fragment;
  };
  const std::vector<Case> cases = {
      {base, "--gcode needs --feed"},
      {base + " --feed 0", "--feed must be between 1 and 20000 mm/min"},
      {base + " --feed -5", "--feed must be between"},
      {base + " --feed 1e9", "--feed must be between"},
      {base + " --feed nan", "--feed"},
      {base + " --feed fast", "--feed"},
      {base + " --feed 1200 --valve-on M2", "--valve-on: M2"},
      {base + " --feed 1200 --valve-on 'M8 X10'", "--valve-on expects an M word"},
      {base + " --feed 1200 --valve-on G1", "--valve-on expects an M word"},
      {base + " --feed 1200 --valve-off ''", "--valve-off expects an M word"},
      {base + " --feed 1200 --valve-on M9", "must be different M words"},
      {sample() + " -o " + p("codes.txt") + " --feed 1200", "--feed requires --gcode"},
      {sample() + " -o " + p("codes.txt") + " --valve-on M7", "--valve-on requires --gcode"},
      {sample(), "nothing to write"},
      {sample() + " -o " + p("path.nc") + " --gcode " + p("path.nc") + " --feed 1200", "same file"},
  };
  for (const Case& c : cases) {
    EXPECT_EQ(run(c.args), 2) << c.args;
    expect_one_line_error(c.fragment);
    EXPECT_FALSE(fs::exists(dir_ / "codes.txt")) << c.args;
    EXPECT_FALSE(fs::exists(dir_ / "path.nc")) << c.args;
  }
}

TEST_F(SealpathGcode, UnwritableGcodeExit7AndLeavesNothing) {
  // The codes file can be written, the G-code cannot (its directory would be under a file).
  std::ofstream(dir_ / "plain") << "a file";
  EXPECT_EQ(run(sample() + " -o " + p("codes.txt") + " --gcode " + p("plain") + "/path.nc --feed 1200"), 7);
  expect_one_line_error("plain");
  EXPECT_FALSE(fs::exists(dir_ / "codes.txt"));
  std::size_t entries = 0;
  for (const auto& entry : fs::directory_iterator(dir_)) entries += entry.path().filename() != "stdout" && entry.path().filename() != "stderr" ? 1u : 0u;
  EXPECT_EQ(entries, 1u);  // only "plain": no temporary file left
}

}  // namespace
