// CODES.txt: write/read round trip, the bare form, and errors that name file, line and column.
#include "autoseal/codes_file.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <unistd.h>

#include "autoseal/atomic_write.h"

namespace autoseal {
namespace {

namespace fs = std::filesystem;

class CodesFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("codes_file_test_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  fs::path write_text(const std::string& name, const std::string& text) {
    const fs::path path = dir_ / name;
    std::ofstream(path, std::ios::binary) << text;
    return path;
  }

  fs::path dir_;
};

CodesFile sample_file() {
  CodesFile file;
  file.source = "engine_block.jpg";
  file.mm_per_px = 1.25;
  file.step_mm = 1.25;
  file.start_px = PointXY{14, 70};
  file.start_mm = PointXY{17.5, -87.5};
  file.direction = PathDirection::kClockwise;
  file.codes = {DirectionCode::kNorthEast, DirectionCode::kEast, DirectionCode::kSouth,
                DirectionCode::kWest, DirectionCode::kNorth};
  file.length_mm = path_length_mm(file.codes, 1.25);
  return file;
}

TEST_F(CodesFileTest, WriteThenReadGivesTheSameFile) {
  const CodesFile written = sample_file();
  const fs::path path = dir_ / "codes.txt";
  write_codes_file(path, written);
  const CodesFile read = read_codes_file(path);
  EXPECT_EQ(read.format, std::string(kCodesFileFormat));
  EXPECT_EQ(read.source, written.source);
  EXPECT_EQ(read.mm_per_px, written.mm_per_px);
  EXPECT_EQ(read.step_mm, written.step_mm);
  EXPECT_EQ(read.start_px, written.start_px);
  EXPECT_EQ(read.start_mm, written.start_mm);
  EXPECT_EQ(read.direction, written.direction);
  ASSERT_TRUE(read.count.has_value());
  EXPECT_EQ(*read.count, written.codes.size());
  EXPECT_EQ(read.length_mm, written.length_mm);  // shortest round-trip formatting: exact
  EXPECT_EQ(read.codes, written.codes);
}

TEST_F(CodesFileTest, WrittenTextHasTheIssueHeadersThenOneCodePerLine) {
  const std::string text = format_codes_file(sample_file());
  EXPECT_EQ(text.rfind("# format: autoseal-codes 1\n", 0), 0u);
  for (const char* key : {"# source: engine_block.jpg\n", "# mm_per_px: 1.25\n", "# step_mm: 1.25\n",
                          "# start_px: 14 70\n", "# start_mm: 17.5 -87.5\n", "# direction: cw\n",
                          "# count: 5\n", "# length_mm: "}) {
    EXPECT_NE(text.find(key), std::string::npos) << key;
  }
  EXPECT_NE(text.find("# length_mm: 6.767766952966369\n3\n4\n6\n8\n2\n"), std::string::npos) << text;
}

TEST_F(CodesFileTest, ReadsTheBareFormWithCommasAndWhitespace) {
  const fs::path path = write_text("bare.txt", "3, 3,2 ,3\t4\r\n\n 8,2,,2 1 2\n2");
  const CodesFile file = read_codes_file(path);
  EXPECT_FALSE(file.format.has_value());
  EXPECT_FALSE(file.count.has_value());
  const std::vector<DirectionCode> expected = {
      DirectionCode::kNorthEast, DirectionCode::kNorthEast, DirectionCode::kNorth,
      DirectionCode::kNorthEast, DirectionCode::kEast,      DirectionCode::kWest,
      DirectionCode::kNorth,     DirectionCode::kNorth,     DirectionCode::kNorthWest,
      DirectionCode::kNorth,     DirectionCode::kNorth};
  EXPECT_EQ(file.codes, expected);
}

TEST_F(CodesFileTest, ZeroIsAValidCodeInTheBareForm) {
  const CodesFile file = parse_codes_file("0 4 0", "mem");
  ASSERT_EQ(file.codes.size(), 3u);
  EXPECT_EQ(file.codes[0], DirectionCode::kStop);
}

void expect_error_at(const std::string& text, std::size_t line, std::size_t column,
                     const std::string& fragment) {
  try {
    parse_codes_file(text, "codes.txt");
    ADD_FAILURE() << "no error for: " << text;
  } catch (const CodesFileError& error) {
    EXPECT_EQ(error.file(), "codes.txt");
    EXPECT_EQ(error.line(), line) << error.what();
    EXPECT_EQ(error.column(), column) << error.what();
    EXPECT_NE(std::string(error.what()).find(fragment), std::string::npos) << error.what();
    if (line > 0 && column > 0) {
      const std::string prefix = "codes.txt:" + std::to_string(line) + ":" + std::to_string(column) + ": ";
      EXPECT_EQ(std::string(error.what()).rfind(prefix, 0), 0u) << error.what();
    }
  }
}

TEST_F(CodesFileTest, ANineNamesItsLineAndColumn) {
  expect_error_at("3\n4\n  9\n2\n", 3, 3, "expected a direction code 0..8, found '9'");
}

TEST_F(CodesFileTest, ALetterNamesItsLineAndColumn) {
  expect_error_at("# format: autoseal-codes 1\n3\n3,x,2\n", 3, 3, "found 'x'");
}

TEST_F(CodesFileTest, MultiDigitAndNegativeTokensAreRejected) {
  expect_error_at("3 12\n", 1, 3, "found '12'");
  expect_error_at("3\n-1\n", 2, 1, "found '-1'");
}

TEST_F(CodesFileTest, CountThatDisagreesIsAnErrorOnTheCountLine) {
  expect_error_at("# format: autoseal-codes 1\n# count: 4\n3\n3\n3\n", 2, 0, "count 4 but the file holds 3");
}

TEST_F(CodesFileTest, EmptyFileOrHeaderOnlyIsAnError) {
  expect_error_at("", 0, 0, "no direction codes");
  expect_error_at("# format: autoseal-codes 1\n# count: 0\n\n", 0, 0, "no direction codes");
}

TEST_F(CodesFileTest, BadHeaderValuesNameTheValue) {
  expect_error_at("# format: autoseal-codes 2\n3\n", 1, 11, "unsupported format");
  expect_error_at("# step_mm: -1\n3\n", 1, 12, "positive number for 'step_mm'");
  expect_error_at("# start_mm: 1.5\n3\n", 1, 13, "two numbers");
  expect_error_at("# direction: left\n3\n", 1, 14, "'cw' or 'ccw'");
  expect_error_at("# mm_per_px: 1.2.5\n3\n", 1, 14, "expected a number");
}

TEST_F(CodesFileTest, RegistrationHeadersRoundTripAndAreChecked) {
  CodesFile written = sample_file();
  written.start_machine_mm = PointXY{67.5, 262.5};
  written.frame = PathFrame::kMachine;
  written.registration = "mat-aruco";
  written.part_height_mm = 150;
  written.camera_rms_px = 0.31;
  written.fiducial_rms_px = 0.12;
  const CodesFile read = parse_codes_file(format_codes_file(written), "mem");
  EXPECT_EQ(read.frame, PathFrame::kMachine);
  EXPECT_EQ(read.registration, "mat-aruco");
  EXPECT_EQ(read.part_height_mm, 150.0);
  EXPECT_EQ(read.camera_rms_px, 0.31);
  EXPECT_EQ(read.fiducial_rms_px, 0.12);
  EXPECT_TRUE(read.other_header.empty());
  expect_error_at("# frame: table\n3\n", 1, 10, "'field' or 'machine'");
  expect_error_at("# part_height_mm: -5\n3\n", 1, 19, "value >= 0 for 'part_height_mm'");
  expect_error_at("# fiducial_rms_px: x\n3\n", 1, 20, "expected a number");
  expect_error_at("# frame: machine\n3\n", 0, 0, "no 'start_machine_mm'");
}

TEST_F(CodesFileTest, UnknownHeadersAndProseCommentsAreKept) {
  const CodesFile file = parse_codes_file("# made by hand\n# operator: ana\n4\n8\n", "mem");
  ASSERT_EQ(file.other_header.size(), 1u);
  EXPECT_EQ(file.other_header[0].first, "operator");
  EXPECT_EQ(file.other_header[0].second, "ana");
}

TEST_F(CodesFileTest, MissingFileAndBinaryFileAreErrorsNamingTheFile) {
  try {
    read_codes_file(dir_ / "absent.txt");
    ADD_FAILURE();
  } catch (const CodesFileError& error) {
    EXPECT_NE(std::string(error.what()).find("absent.txt"), std::string::npos);
  }
  const fs::path binary = write_text("bin.txt", std::string("3\n4\0\x01", 5));
  EXPECT_THROW(read_codes_file(binary), CodesFileError);
}

TEST_F(CodesFileTest, WriterRefusesAWrongCountAndEmptyCodes) {
  CodesFile file = sample_file();
  file.count = 99;
  EXPECT_THROW(format_codes_file(file), std::invalid_argument);
  file.count.reset();
  file.codes.clear();
  EXPECT_THROW(format_codes_file(file), std::invalid_argument);
}

TEST_F(CodesFileTest, FailedWriteLeavesTheOldFileAndNoTemporary) {
  const fs::path path = dir_ / "codes.txt";
  write_text("codes.txt", "old\n");
  CodesFile bad = sample_file();
  bad.codes.clear();
  EXPECT_THROW(write_codes_file(path, bad), std::invalid_argument);
  EXPECT_THROW(write_codes_file(dir_ / "missing_dir" / "codes.txt", sample_file()), OutputFileError);
  EXPECT_THROW(write_file_atomically(dir_, "x"), OutputFileError);
  std::ifstream stream(path);
  std::string content;
  std::getline(stream, content);
  EXPECT_EQ(content, "old");
  std::size_t entries = 0;
  for (const auto& entry : fs::directory_iterator(dir_)) {
    (void)entry;
    ++entries;
  }
  EXPECT_EQ(entries, 1u) << "a temporary file was left behind";
}

TEST_F(CodesFileTest, PathLengthCountsDiagonalsAsRootTwo) {
  EXPECT_DOUBLE_EQ(path_length_mm({DirectionCode::kEast, DirectionCode::kNorthEast, DirectionCode::kStop}, 2.0),
                   2.0 + 2.0 * std::sqrt(2.0));
}

}  // namespace
}  // namespace autoseal
