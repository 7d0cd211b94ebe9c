// camera.yml: written and read back equal; OpenCV's own sample file read; every corrupt variant
// refused with an error that names the file and the key.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include <unistd.h>

#include <opencv2/core/persistence.hpp>

#include "autoseal/atomic_write.h"
#include "autoseal/registration/camera_file.h"

namespace {

namespace fs = std::filesystem;
using autoseal::registration::CameraFile;
using autoseal::registration::CameraFileError;
using autoseal::registration::read_camera_file;
using autoseal::registration::write_camera_file;

class CameraFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("camera_file_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  static CameraFile sample() {
    CameraFile f;
    f.model.camera_matrix = cv::Matx33d(1234.5678901234567, 0, 651.25, 0, 1230.125, 470.0625, 0, 0, 1);
    f.model.distortion = (cv::Mat_<double>(1, 5) << -0.281234567890123, 0.1012345, 0.000812, -0.000634, -0.0153);
    f.model.image_size = cv::Size(1280, 960);
    f.model.avg_reprojection_error = 0.123456789012345;
    f.record.calibration_time = "2026-12-18T12:53:02Z";
    f.record.nr_of_frames = 3;
    f.record.board_inner_corners = cv::Size(9, 6);
    f.record.square_size_mm = 25.0;
    f.record.per_view_reprojection_errors = {0.1, 0.2, 0.3125};
    f.record.coverage = 0.61;
    return f;
  }

  // camera.yml as written from sample(), with `from` replaced by `to` (which must be there).
  fs::path variant(const std::string& from, const std::string& to) {
    std::string text = autoseal::registration::camera_file_text(sample());
    const size_t at = text.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    if (at != std::string::npos) text.replace(at, from.size(), to);
    return write_text("camera.yml", text);
  }
  // camera.yml with the required keys of sample(), `key` given the matrix `value` instead.
  fs::path with_matrix(const std::string& key, const cv::Mat& value) {
    const CameraFile f = sample();
    const fs::path path = dir_ / "camera.yml";
    cv::FileStorage out(path.string(), cv::FileStorage::WRITE);
    out << "camera_matrix" << (key == "camera_matrix" ? value : cv::Mat(f.model.camera_matrix));
    out << "distortion_coefficients" << (key == "distortion_coefficients" ? value : f.model.distortion);
    out << "image_width" << 1280 << "image_height" << 960 << "avg_reprojection_error" << 0.2;
    return path;
  }
  fs::path write_text(const std::string& name, const std::string& text) {
    std::ofstream(dir_ / name) << text;
    return dir_ / name;
  }
  // The error read_camera_file gives for `path` (fails the test if it reads).
  static CameraFileError error_for(const fs::path& path) {
    try {
      read_camera_file(path);
    } catch (const CameraFileError& e) {
      return e;
    }
    ADD_FAILURE() << path << " was read";
    return CameraFileError(path, "", "");
  }
  static void expect_names(const CameraFileError& e, const fs::path& path, const std::string& key,
                           const std::string& expected) {
    const std::string what = e.what();
    EXPECT_EQ(e.key(), key) << what;
    EXPECT_NE(what.find(path.string()), std::string::npos) << what;
    if (!key.empty()) {
      EXPECT_NE(what.find("'" + key + "'"), std::string::npos) << what;
    }
    EXPECT_NE(what.find(expected), std::string::npos) << what;
  }

  fs::path dir_;
};

TEST_F(CameraFileTest, WrittenFileReadsBackEqual) {
  const CameraFile written = sample();
  write_camera_file(dir_ / "camera.yml", written);
  const CameraFile read = read_camera_file(dir_ / "camera.yml");
  EXPECT_EQ(read.model.camera_matrix, written.model.camera_matrix);
  ASSERT_EQ(read.model.distortion.size(), cv::Size(5, 1));
  EXPECT_EQ(cv::norm(read.model.distortion, written.model.distortion, cv::NORM_INF), 0.0);
  EXPECT_EQ(read.model.image_size, written.model.image_size);
  EXPECT_EQ(read.model.avg_reprojection_error, written.model.avg_reprojection_error);
  EXPECT_EQ(read.record.calibration_time, written.record.calibration_time);
  EXPECT_EQ(read.record.nr_of_frames, 3);
  EXPECT_EQ(read.record.board_inner_corners, cv::Size(9, 6));
  EXPECT_EQ(read.record.square_size_mm, 25.0);
  EXPECT_EQ(read.record.per_view_reprojection_errors, written.record.per_view_reprojection_errors);
  EXPECT_EQ(read.record.coverage, 0.61);
  // Only camera.yml in the directory: the temporary file was renamed over it.
  EXPECT_EQ(std::distance(fs::directory_iterator(dir_), fs::directory_iterator()), 1);
}

TEST_F(CameraFileTest, ReadsOpenCvsOwnSampleCalibration) {
  // OpenCV's calibration sample writes the distortion as 5 x 1 and has none of our record's keys.
  const CameraFile f = read_camera_file(fs::path(OPENCV_SAMPLE_DATA) / "left_intrinsics.yml");
  EXPECT_NEAR(f.model.camera_matrix(0, 0), 535.9157, 1e-3);
  EXPECT_EQ(f.model.image_size, cv::Size(640, 480));
  EXPECT_EQ(f.model.distortion.size(), cv::Size(5, 1));
  EXPECT_EQ(f.record.nr_of_frames, 0);
}

TEST_F(CameraFileTest, AModelItWouldRefuseIsNeverWritten) {
  CameraFile bad = sample();
  bad.model.camera_matrix(0, 0) = -1;
  EXPECT_THROW(write_camera_file(dir_ / "camera.yml", bad), CameraFileError);
  CameraFile bad_record = sample();
  bad_record.record.coverage = 1.5;
  EXPECT_THROW(write_camera_file(dir_ / "camera.yml", bad_record), CameraFileError);
  bad_record = sample();
  bad_record.record.per_view_reprojection_errors.push_back(0.4);  // 4 errors for 3 frames
  EXPECT_THROW(write_camera_file(dir_ / "camera.yml", bad_record), CameraFileError);
  EXPECT_FALSE(fs::exists(dir_ / "camera.yml"));
  EXPECT_THROW(write_camera_file(dir_ / "no_such_dir" / "camera.yml", sample()), autoseal::OutputFileError);
}

TEST_F(CameraFileTest, MissingFileEmptyFileAndNotYamlNameTheFile) {
  expect_names(error_for(dir_ / "absent.yml"), dir_ / "absent.yml", "", "no such file");
  expect_names(error_for(write_text("empty.yml", "")), dir_ / "empty.yml", "", "empty");
  expect_names(error_for(write_text("junk.yml", "camera_matrix: [1, 2\n  ::: }{")), dir_ / "junk.yml", "",
               "not an OpenCV FileStorage");
  expect_names(error_for(write_text("nokeys.yml", "%YAML:1.0\n---\n")), dir_ / "nokeys.yml", "", "not an OpenCV FileStorage file of keys");
  expect_names(error_for(write_text("other.yml", "%YAML:1.0\n---\nfocal: 500\n")), dir_ / "other.yml", "camera_matrix", "missing");
  expect_names(error_for(dir_), dir_, "", "directory");
}

TEST_F(CameraFileTest, EachMissingRequiredKeyIsNamed) {
  const std::string text = autoseal::registration::camera_file_text(sample());
  for (const std::string key : {"camera_matrix", "distortion_coefficients", "image_width", "image_height",
                                "avg_reprojection_error"}) {
    // Renaming the key removes it.
    std::string without = text;
    const size_t at = without.find(key + ":");
    ASSERT_NE(at, std::string::npos) << key;
    without.replace(at, key.size(), "x_" + key);
    const fs::path path = write_text("camera.yml", without);
    expect_names(error_for(path), path, key, "missing");
  }
}

TEST_F(CameraFileTest, WrongShapesAndValuesAreNamedWithWhatWasExpected) {
  // camera_matrix 2 x 3.
  fs::path p = variant("camera_matrix: !!opencv-matrix\n   rows: 3", "camera_matrix: !!opencv-matrix\n   rows: 2");
  expect_names(error_for(p), p, "camera_matrix", "expected rows x cols numbers in data, found 2 x 3 with 9");
  p = with_matrix("camera_matrix", cv::Mat::eye(2, 3, CV_64F) * 500);
  expect_names(error_for(p), p, "camera_matrix", "expected a 3 x 3 matrix, found 2 x 3");
  p = with_matrix("camera_matrix", (cv::Mat_<double>(3, 3) << 500, 0, 640, 0, 500, 480, 0.1, 0, 1));
  expect_names(error_for(p), p, "camera_matrix", "expected the form [fx s cx; 0 fy cy; 0 0 1]");
  // A negative focal length.
  p = variant("data: [ 1.", "data: [ -1.");  // the first matrix is camera_matrix: fx
  expect_names(error_for(p), p, "camera_matrix", "fx (row 0, column 0) > 0");
  // A principal point outside the image (image_width 600 < cx 651).
  p = variant("image_width: 1280", "image_width: 600");
  expect_names(error_for(p), p, "camera_matrix", "principal point inside");
  // camera_matrix as a plain number.
  p = variant("camera_matrix: !!opencv-matrix", "camera_matrix: 3\nold_camera_matrix: !!opencv-matrix");
  expect_names(error_for(p), p, "camera_matrix", "expected an opencv-matrix");
  // Distortion with 3 coefficients.
  p = with_matrix("distortion_coefficients", cv::Mat::zeros(1, 3, CV_64F));
  expect_names(error_for(p), p, "distortion_coefficients", "N = 4, 5, 8, 12 or 14, found 1 x 3");
  p = with_matrix("distortion_coefficients", cv::Mat::zeros(2, 5, CV_64F));
  expect_names(error_for(p), p, "distortion_coefficients", "1 x N or N x 1 matrix");
  p = variant("   rows: 1\n   cols: 5\n", "   rows: 1\n   cols: 3\n");
  expect_names(error_for(p), p, "distortion_coefficients", "found 1 x 3 with 5 numbers");
  // Image size not positive, or not an integer.
  p = variant("image_height: 960", "image_height: -960");
  expect_names(error_for(p), p, "image_height", "positive integer");
  p = variant("image_height: 960", "image_height: tall");
  expect_names(error_for(p), p, "image_height", "expected an integer");
  // A negative RMS.
  p = variant("avg_reprojection_error: ", "avg_reprojection_error: -");
  expect_names(error_for(p), p, "avg_reprojection_error", ">= 0");
  // The record, when present, is checked too.
  p = variant("coverage: ", "coverage: 4");  // 4.6
  expect_names(error_for(p), p, "coverage", "fraction");
  p = variant("nr_of_frames: 3", "nr_of_frames: 4");
  expect_names(error_for(p), p, "per_view_reprojection_errors", "one error per frame");
}

TEST_F(CameraFileTest, DistortionAsAColumnAndOfEveryValidLengthIsRead) {
  for (const int n : {4, 5, 8, 12, 14}) {
    CameraFile f = sample();
    f.model.distortion = cv::Mat::zeros(1, n, CV_64F);
    write_camera_file(dir_ / "camera.yml", f);
    EXPECT_EQ(read_camera_file(dir_ / "camera.yml").model.distortion.cols, n);
  }
  for (const int n : {3, 6, 15}) {
    CameraFile f = sample();
    f.model.distortion = cv::Mat::zeros(1, n, CV_64F);
    EXPECT_THROW(write_camera_file(dir_ / "camera.yml", f), CameraFileError) << n;
  }
  const fs::path p = variant("   rows: 1\n   cols: 5\n", "   rows: 5\n   cols: 1\n");
  EXPECT_EQ(read_camera_file(p).model.distortion.size(), cv::Size(5, 1));
}

}  // namespace
