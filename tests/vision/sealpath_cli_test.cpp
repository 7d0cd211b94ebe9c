// The sealpath program: outputs, distinct exit codes for each kind of bad input, no partial output.
#include <gtest/gtest.h>

#include "autoseal/testing/program_dir.h"

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <sys/wait.h>
#include <unistd.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "autoseal/codes_file.h"
#include "scene/scene.h"

namespace {

namespace fs = std::filesystem;

class SealpathCli : public ::testing::Test {
 protected:
  void SetUp() override {
    autoseal::scene::SceneOptions o;
    o.part = autoseal::scene::PartKind::kEngineBlock;
    cv::imwrite((dir_ / "part.png").string(), autoseal::scene::render_scene(o).image);
  }

  int run(const std::string& args) { return folder_.run(SEALPATH_EXE, args); }
  std::string read(const std::string& name) { return folder_.read(name); }
  std::string p(const std::string& name) { return (dir_ / name).string(); }
  bool no_outputs() { return !fs::exists(dir_ / "codes.txt") && !fs::exists(dir_ / "o.png") && !fs::exists(dir_ / "p.json"); }
  void expect_one_line_error(const std::string& fragment) {
    const std::string err = read("stderr");
    EXPECT_NE(err.find(fragment), std::string::npos) << err;
    EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
  }

  autoseal::testing::ProgramDir folder_{"sealpath_cli"};
  fs::path dir_ = folder_.path();
};

TEST_F(SealpathCli, WritesCodesOverlayAndJsonAndSaysWhere) {
  ASSERT_EQ(run(p("part.png") + " -o " + p("codes.txt") + " --overlay " + p("o.png") + " --json " + p("p.json")), 0) << read("stderr");
  const autoseal::CodesFile codes = autoseal::read_codes_file(dir_ / "codes.txt");
  EXPECT_EQ(codes.format, std::string("autoseal-codes 1"));
  EXPECT_EQ(codes.source, std::string("part.png"));
  EXPECT_EQ(codes.count, codes.codes.size());
  EXPECT_GT(codes.codes.size(), 500u);
  EXPECT_EQ(cv::imread(p("o.png")).cols, 640);
  const std::string json = read("p.json");
  EXPECT_NE(json.find("\"points_mm\""), std::string::npos);
  EXPECT_NE(json.find("\"count\": " + std::to_string(codes.codes.size())), std::string::npos);
  const std::string out = read("stdout");
  EXPECT_NE(out.find(p("codes.txt")), std::string::npos);
  EXPECT_NE(out.find(p("o.png")), std::string::npos);
  EXPECT_NE(out.find(p("p.json")), std::string::npos);
}

TEST_F(SealpathCli, HelpDocumentsTheExitCodes) {
  EXPECT_EQ(run("--help"), 0);
  const std::string out = read("stdout");
  for (const char* line : {"0  ok", "2  usage", "3  cannot read", "4  no part", "5  the part touches", "6  ambiguous", "7  cannot write"}) {
    EXPECT_NE(out.find(line), std::string::npos) << line;
  }
}

TEST_F(SealpathCli, UsageAndAbsurdOptionsExit2) {
  EXPECT_EQ(run(""), 2);
  EXPECT_EQ(run(p("part.png") + " -o " + p("codes.txt") + " --step 0"), 2);
  expect_one_line_error("--step");
  EXPECT_EQ(run(p("part.png") + " -o " + p("codes.txt") + " --field 400x-3"), 2);
  EXPECT_EQ(run(p("part.png") + " -o " + p("codes.txt") + " --field banana"), 2);
  EXPECT_EQ(run(p("part.png") + " -o " + p("codes.txt") + " --inset 1000"), 2);
  EXPECT_EQ(run(p("part.png") + " -o " + p("codes.txt") + " --canny 90,10"), 2);
  EXPECT_EQ(run(p("part.png") + " -o " + p("codes.txt") + " --method magic"), 2);
  EXPECT_EQ(run(p("part.png") + " -o " + p("codes.txt") + " --field 400x400"), 2);  // aspect mismatch
  EXPECT_TRUE(no_outputs());
}

TEST_F(SealpathCli, UnreadableInputsExit3) {
  EXPECT_EQ(run(p("absent.jpg") + " -o " + p("codes.txt")), 3);
  expect_one_line_error("absent.jpg");
  std::ofstream(dir_ / "empty.jpg").close();
  EXPECT_EQ(run(p("empty.jpg") + " -o " + p("codes.txt")), 3);
  std::ofstream(dir_ / "notes.png") << "not an image";
  EXPECT_EQ(run(p("notes.png") + " -o " + p("codes.txt")), 3);
  std::vector<uchar> jpeg;
  cv::imencode(".jpg", cv::imread(p("part.png")), jpeg);
  std::ofstream(dir_ / "cut.jpg", std::ios::binary).write(reinterpret_cast<const char*>(jpeg.data()), static_cast<std::streamsize>(jpeg.size() * 2 / 3));
  EXPECT_EQ(run(p("cut.jpg") + " -o " + p("codes.txt")), 3);
  expect_one_line_error("truncated");
  EXPECT_TRUE(no_outputs());
}

TEST_F(SealpathCli, NoPartEdgeAndAmbiguousExit4To6) {
  cv::imwrite(p("blank.png"), cv::Mat(240, 320, CV_8UC3, cv::Scalar(30, 30, 30)));
  EXPECT_EQ(run(p("blank.png") + " -o " + p("codes.txt")), 4);
  expect_one_line_error("no part");
  autoseal::scene::SceneOptions cut;
  cut.centre_mm = {110, -150};  // the engine block runs off the left edge
  cut.part = autoseal::scene::PartKind::kEngineBlock;
  cv::imwrite(p("cut.png"), autoseal::scene::render_scene(cut).image);
  EXPECT_EQ(run(p("cut.png") + " -o " + p("codes.txt")), 5);
  expect_one_line_error("frame edge");
  EXPECT_EQ(run(p("cut.png") + " -o " + p("codes.txt") + " --method paper"), 5);
  autoseal::scene::SceneOptions two;
  two.second_part = true;
  cv::imwrite(p("two.png"), autoseal::scene::render_scene(two).image);
  EXPECT_EQ(run(p("two.png") + " -o " + p("codes.txt")), 6);
  expect_one_line_error("ambiguous");
  EXPECT_TRUE(no_outputs());
}

TEST_F(SealpathCli, UnwritableOutputExit7AndLeavesNothing) {
  fs::create_directories(dir_ / "ro");
  fs::permissions(dir_ / "ro", fs::perms::owner_read | fs::perms::owner_exec);
  const bool root = ::geteuid() == 0;  // root ignores directory permissions; use a path under a file
  const std::string target = root ? p("part.png") + "/codes.txt" : p("ro") + "/codes.txt";
  EXPECT_EQ(run(p("part.png") + " -o " + target), 7);
  expect_one_line_error("cannot write");
  // The codes could be written but the overlay cannot: the codes file is removed again.
  EXPECT_EQ(run(p("part.png") + " -o " + p("codes.txt") + " --overlay " + p("part.png") + "/o.png"), 7);
  EXPECT_FALSE(fs::exists(dir_ / "codes.txt"));
  fs::permissions(dir_ / "ro", fs::perms::owner_all);
  EXPECT_TRUE(fs::is_empty(dir_ / "ro"));
}

}  // namespace
