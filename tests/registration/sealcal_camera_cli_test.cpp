// `sealcal camera` as a program: what it prints, its exit codes, and that a refusal writes nothing.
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

#include "autoseal/registration/camera_file.h"

namespace {

namespace fs = std::filesystem;

class SealcalCamera : public ::testing::Test {
 protected:
  void SetUp() override {
    for (int i = 1; i <= 14; ++i) {
      const fs::path p = fs::path(OPENCV_SAMPLE_DATA) / ((i < 10 ? "left0" : "left") + std::to_string(i) + ".jpg");
      if (fs::exists(p)) photos_.push_back(p.string());
    }
  }

  int run(const std::string& args) { return folder_.run(SEALCAL_EXE, "camera " + args); }
  std::string read(const std::string& name) { return folder_.read(name); }
  std::string photos(size_t count) {
    std::string list;
    for (size_t i = 0; i < count && i < photos_.size(); ++i) list += photos_[i] + " ";
    return list;
  }
  std::string out() { return (dir_ / "camera.yml").string(); }
  bool nothing_written() {
    for (const auto& entry : fs::directory_iterator(dir_)) {
      const std::string name = entry.path().filename().string();
      if (name != "stdout" && name != "stderr" && name != "small.png" && name != "notes.jpg") return false;
    }
    return true;
  }

  autoseal::testing::ProgramDir folder_{"sealcal_camera"};
  fs::path dir_ = folder_.path();
  std::vector<std::string> photos_;
};

TEST_F(SealcalCamera, CalibratesTheSamplePhotosAndReportsEachView) {
  ASSERT_EQ(photos_.size(), 13u);
  std::ofstream(dir_ / "notes.jpg") << "not a photo\n";
  ASSERT_EQ(run(photos(13) + (dir_ / "notes.jpg").string() + " -o " + out()), 0) << read("stderr");
  const std::string text = read("stdout");
  EXPECT_NE(text.find("14 photos, 13 used"), std::string::npos) << text;
  EXPECT_NE(text.find("left01.jpg: used, error 0."), std::string::npos) << text;
  EXPECT_NE(text.find("notes.jpg: dropped: not an image"), std::string::npos) << text;
  EXPECT_NE(text.find("RMS reprojection error: 0."), std::string::npos) << text;
  EXPECT_NE(text.find("coverage: "), std::string::npos) << text;
  // OpenCV's sample views keep to the middle of the frame: the user is told to add edge views.
  EXPECT_NE(text.find("hint: the boards cover little of the image"), std::string::npos) << text;
  const autoseal::registration::CameraFile f = autoseal::registration::read_camera_file(out());
  EXPECT_LT(f.model.avg_reprojection_error, 1.0);
  EXPECT_EQ(f.record.nr_of_frames, 13);
  EXPECT_EQ(f.record.calibration_time.size(), 20u) << f.record.calibration_time;
}

TEST_F(SealcalCamera, FewerThanEightViewsAreRefusedAndNothingIsWritten) {
  EXPECT_EQ(run(photos(7) + "-o " + out()), 4);
  EXPECT_NE(read("stderr").find("refused, nothing written: only 7 usable views"), std::string::npos) << read("stderr");
  EXPECT_NE(read("stdout").find("left01.jpg: board found"), std::string::npos) << read("stdout");
  EXPECT_TRUE(nothing_written());
}

TEST_F(SealcalCamera, ARefusalLeavesAnEarlierCameraFileAsItWas) {
  std::ofstream(dir_ / "camera.yml") << "earlier\n";
  EXPECT_EQ(run(photos(5) + "-o " + out()), 4);
  EXPECT_EQ(read("camera.yml"), "earlier\n");
}

TEST_F(SealcalCamera, PhotosOfDifferentSizesAreRefused) {
  cv::Mat small;
  cv::resize(cv::imread(photos_[0]), small, cv::Size(320, 240), 0, 0, cv::INTER_AREA);
  ASSERT_TRUE(cv::imwrite((dir_ / "small.png").string(), small));
  EXPECT_EQ(run(photos(13) + (dir_ / "small.png").string() + " -o " + out()), 4);
  EXPECT_NE(read("stderr").find("different sizes"), std::string::npos) << read("stderr");
  EXPECT_TRUE(nothing_written());
}

TEST_F(SealcalCamera, AMissingPhotoExits3) {
  EXPECT_EQ(run(photos(13) + (dir_ / "left99.jpg").string() + " -o " + out()), 3);
  EXPECT_NE(read("stderr").find("left99.jpg: no such file"), std::string::npos) << read("stderr");
  EXPECT_TRUE(nothing_written());
}

TEST_F(SealcalCamera, UsageErrorsExit2) {
  EXPECT_EQ(run(photos(13)), 2);  // no -o
  EXPECT_EQ(run("-o " + out()), 2);  // no photos
  EXPECT_EQ(run(photos(13) + "-o " + out() + " --cols 1"), 2);
  EXPECT_NE(read("stderr").find("--cols 1 out of range"), std::string::npos) << read("stderr");
  EXPECT_EQ(run(photos(13) + "-o " + out() + " --rows 51"), 2);
  EXPECT_EQ(run(photos(13) + "-o " + out() + " --square 0.5"), 2);
  EXPECT_EQ(run(photos(13) + "-o " + out() + " --square wide"), 2);
  EXPECT_TRUE(nothing_written());
}

TEST_F(SealcalCamera, AnUnwritableOutputExits7) {
  EXPECT_EQ(run(photos(13) + "-o " + (dir_ / "no_such_dir" / "camera.yml").string()), 7);
  EXPECT_EQ(run(photos(13) + "-o " + dir_.string()), 7);
  EXPECT_TRUE(nothing_written());
}

}  // namespace
