// The chessboard calibration on OpenCV's own sample photos (real lens, real board) and on views
// rendered through a known camera; the views it drops and the calibrations it refuses.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <unistd.h>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "autoseal/registration/calibration.h"
#include "autoseal/registration/camera_file.h"
#include "chessboard_render.h"

namespace {

namespace fs = std::filesystem;
using namespace autoseal::registration;

// OpenCV's sample views left01.jpg .. left14.jpg (left10 is not in the set): 640 x 480, 9 x 6.
std::vector<fs::path> sample_photos() {
  std::vector<fs::path> photos;
  for (int i = 1; i <= 14; ++i) {
    const fs::path p = fs::path(OPENCV_SAMPLE_DATA) / ((i < 10 ? "left0" : "left") + std::to_string(i) + ".jpg");
    if (fs::exists(p)) photos.push_back(p);
  }
  return photos;
}

CalibrationErrorKind error_kind(const std::function<void()>& f, std::string* message = nullptr) {
  try {
    f();
  } catch (const CalibrationError& e) {
    if (message != nullptr) *message = e.what();
    return e.kind();
  }
  ADD_FAILURE() << "no CalibrationError";
  return CalibrationErrorKind::kBadOption;
}

class SamplePhotos : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    photos_ = new std::vector<fs::path>(sample_photos());
    views_ = new std::vector<CalibrationView>(find_board_views(*photos_, BoardOptions{}));
  }
  static void TearDownTestSuite() {
    delete views_;
    delete photos_;
  }
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("calibration_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  static std::vector<fs::path>* photos_;
  static std::vector<CalibrationView>* views_;
  fs::path dir_;
};
std::vector<fs::path>* SamplePhotos::photos_ = nullptr;
std::vector<CalibrationView>* SamplePhotos::views_ = nullptr;

TEST_F(SamplePhotos, ThirteenOpenCvPhotosCalibrateToASubPixelRms) {
  ASSERT_EQ(photos_->size(), 13u) << "the opencv-doc package's left01..left14.jpg, without left10";
  const Calibration c = calibrate_from_views(*views_, BoardOptions{});
  EXPECT_EQ(c.used_views, 13);
  EXPECT_LT(c.model.avg_reprojection_error, 0.5);  // OpenCV's own sample result: 0.39 px
  EXPECT_EQ(c.model.image_size, cv::Size(640, 480));
  // OpenCV's left_intrinsics.yml (the same photos): fx = fy = 535.9, (342.3, 235.6).
  EXPECT_NEAR(c.model.camera_matrix(0, 0), 536.0, 15.0);
  EXPECT_NEAR(c.model.camera_matrix(1, 1), 536.0, 15.0);
  EXPECT_NEAR(c.model.camera_matrix(0, 2), 342.0, 15.0);
  EXPECT_NEAR(c.model.camera_matrix(1, 2), 235.0, 15.0);
  EXPECT_LT(c.model.distortion.at<double>(0), 0.0) << "a barrel-distorting lens: k1 < 0";
  ASSERT_EQ(c.views.size(), 13u);
  for (const CalibrationView& v : c.views) {
    EXPECT_TRUE(v.used) << v.file << ": " << v.dropped_because;
    EXPECT_GT(v.rms_px, 0.0);
    EXPECT_LT(v.rms_px, 1.0) << v.file;
  }
  EXPECT_GT(c.coverage, 0.3);
  EXPECT_LT(c.coverage, 0.9);
}

TEST_F(SamplePhotos, WrittenCameraFileReadsBackEqual) {
  const BoardOptions board;
  const Calibration c = calibrate_from_views(*views_, board);
  write_camera_file(dir_ / "camera.yml", camera_file_for(c, board, "2026-12-18T13:00:00Z"));
  const CameraFile f = read_camera_file(dir_ / "camera.yml");
  EXPECT_EQ(f.model.camera_matrix, c.model.camera_matrix);
  EXPECT_EQ(cv::norm(f.model.distortion, c.model.distortion, cv::NORM_INF), 0.0);
  EXPECT_EQ(f.model.image_size, c.model.image_size);
  EXPECT_EQ(f.model.avg_reprojection_error, c.model.avg_reprojection_error);
  EXPECT_EQ(f.record.nr_of_frames, 13);
  EXPECT_EQ(f.record.board_inner_corners, cv::Size(9, 6));
  EXPECT_EQ(f.record.per_view_reprojection_errors.size(), 13u);
  EXPECT_EQ(f.record.coverage, c.coverage);
}

TEST_F(SamplePhotos, FewerThanEightUsableViewsAreRefused) {
  std::vector<CalibrationView> seven(views_->begin(), views_->begin() + 7);
  std::string message;
  EXPECT_EQ(error_kind([&] { calibrate_from_views(seven, BoardOptions{}); }, &message), CalibrationErrorKind::kRefused);
  EXPECT_NE(message.find("only 7 usable views"), std::string::npos) << message;
  // Eight are enough.
  std::vector<CalibrationView> eight(views_->begin(), views_->begin() + 8);
  EXPECT_EQ(calibrate_from_views(eight, BoardOptions{}).used_views, 8);
}

TEST_F(SamplePhotos, PhotosOfDifferentSizesAreRefused) {
  std::vector<fs::path> photos = *photos_;
  cv::Mat small;
  cv::resize(cv::imread(photos[3].string()), small, cv::Size(), 0.75, 0.75, cv::INTER_AREA);
  ASSERT_TRUE(cv::imwrite((dir_ / "left04_small.png").string(), small));
  photos[3] = dir_ / "left04_small.png";
  std::string message;
  EXPECT_EQ(error_kind([&] { calibrate_camera(photos, BoardOptions{}); }, &message), CalibrationErrorKind::kRefused);
  EXPECT_NE(message.find("different sizes"), std::string::npos) << message;
  EXPECT_NE(message.find("left04_small.png is 480 x 360"), std::string::npos) << message;
}

TEST_F(SamplePhotos, ANonImageAndAPhotoWithoutTheBoardAreDroppedWithTheirReasons) {
  std::ofstream(dir_ / "notes.jpg") << "not a photo\n";
  ASSERT_TRUE(cv::imwrite((dir_ / "table.png").string(), cv::Mat(480, 640, CV_8U, cv::Scalar(90))));
  std::vector<CalibrationView> views = *views_;
  const std::vector<CalibrationView> extra = find_board_views({dir_ / "notes.jpg", dir_ / "table.png"}, BoardOptions{});
  ASSERT_EQ(extra.size(), 2u);
  EXPECT_FALSE(extra[0].used);
  EXPECT_NE(extra[0].dropped_because.find("not an image"), std::string::npos) << extra[0].dropped_because;
  EXPECT_FALSE(extra[1].used);
  EXPECT_NE(extra[1].dropped_because.find("no 9 x 6 board found"), std::string::npos) << extra[1].dropped_because;
  views.insert(views.begin() + 2, extra.begin(), extra.end());
  const Calibration c = calibrate_from_views(views, BoardOptions{});
  EXPECT_EQ(c.used_views, 13);
  ASSERT_EQ(c.views.size(), 15u);
  EXPECT_EQ(c.views[2].file, dir_ / "notes.jpg");
  EXPECT_FALSE(c.views[2].used);
  EXPECT_EQ(c.views[14].file, photos_->back());
  EXPECT_TRUE(c.views[14].used);
}

TEST_F(SamplePhotos, AnRmsOverOnePixelIsRefused) {
  // Corners wrong by 2 px (as in blurred or mismatched views): no camera fits them within 1 px.
  std::vector<CalibrationView> views = *views_;
  cv::RNG rng(11);
  for (CalibrationView& v : views) {
    for (cv::Point2f& p : v.corners) p += cv::Point2f(static_cast<float>(rng.gaussian(2.0)), static_cast<float>(rng.gaussian(2.0)));
  }
  std::string message;
  EXPECT_EQ(error_kind([&] { calibrate_from_views(views, BoardOptions{}); }, &message), CalibrationErrorKind::kRefused);
  EXPECT_NE(message.find("over the limit of 1.0 px"), std::string::npos) << message;
}

TEST_F(SamplePhotos, TheWrongBoardSizeFindsNoBoard) {
  BoardOptions board;
  board.cols = 7;
  board.rows = 5;
  const std::vector<CalibrationView> views = find_board_views({photos_->front()}, board);
  EXPECT_FALSE(views[0].used);
  EXPECT_NE(views[0].dropped_because.find("no 7 x 5 board"), std::string::npos);
}

TEST(Calibration, MissingPhotosAndDirectoriesAreUnreadableInput) {
  std::string message;
  EXPECT_EQ(error_kind([&] { find_board_views({"/nonexistent/left01.jpg"}, BoardOptions{}); }, &message),
            CalibrationErrorKind::kUnreadableInput);
  EXPECT_NE(message.find("/nonexistent/left01.jpg: no such file"), std::string::npos) << message;
  EXPECT_EQ(error_kind([&] { find_board_views({fs::temp_directory_path()}, BoardOptions{}); }),
            CalibrationErrorKind::kUnreadableInput);
}

TEST(Calibration, BoardOptionsAreRangeChecked) {
  for (const BoardOptions bad : {BoardOptions{1, 6, 25}, BoardOptions{9, 51, 25}, BoardOptions{9, 6, 0.5},
                                 BoardOptions{9, 6, 501}, BoardOptions{9, 6, std::nan("")}}) {
    EXPECT_EQ(error_kind([&] { check_board_options(bad); }), CalibrationErrorKind::kBadOption);
  }
  EXPECT_NO_THROW(check_board_options(BoardOptions{2, 50, 1}));
  EXPECT_NO_THROW(check_board_options(BoardOptions{50, 2, 500}));
}

// Views rendered through a known camera: the calibration recovers it.
TEST(SyntheticViews, RecoverTheKnownCamera) {
  using autoseal::test::ChessboardCamera;
  using autoseal::test::ChessboardSpec;
  ChessboardCamera camera;
  camera.camera_matrix = cv::Matx33d(1150.0, 0, 652.5, 0, 1150.0, 471.25, 0, 0, 1);
  camera.distortion = (cv::Mat_<double>(1, 5) << -0.28, 0.10, 0.0008, -0.0006, -0.015);
  camera.image_size = cv::Size(1280, 960);
  const ChessboardSpec spec;
  std::vector<fs::path> files;
  const fs::path dir = fs::temp_directory_path() / ("synthetic_views_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  int n = 0;
  // Boards in the middle, tilted, and in every corner and along every edge of the frame (as
  // docs/vision.md asks of the user): the distortion is measured out towards the image's corners.
  for (const autoseal::test::ChessboardPose& pose : autoseal::test::calibration_poses(spec)) {
    const cv::Mat photo = autoseal::test::render_chessboard(camera, pose, spec);
    files.push_back(dir / ("view" + std::to_string(n++) + ".png"));
    ASSERT_TRUE(cv::imwrite(files.back().string(), photo));
  }
  const Calibration c = calibrate_camera(files, BoardOptions{});
  for (const CalibrationView& v : c.views) EXPECT_TRUE(v.used) << v.file << ": " << v.dropped_because;
  const cv::Matx33d& k = c.model.camera_matrix;
  EXPECT_NEAR(k(0, 0), 1150.0, 1150.0 * 0.005);
  EXPECT_NEAR(k(1, 1), 1150.0, 1150.0 * 0.005);
  EXPECT_NEAR(k(0, 2), 652.5, 3.0);
  EXPECT_NEAR(k(1, 2), 471.25, 3.0);
  EXPECT_LT(c.model.avg_reprojection_error, 0.2);
  // The distortion: a point near the image corner undistorts to where the true model puts it.
  std::vector<cv::Point2d> corner{{60.0, 50.0}}, by_truth, by_fit;
  cv::undistortPoints(corner, by_truth, camera.camera_matrix, camera.distortion, cv::noArray(), camera.camera_matrix);
  cv::undistortPoints(corner, by_fit, k, c.model.distortion, cv::noArray(), camera.camera_matrix);
  EXPECT_LT(cv::norm(by_truth[0] - by_fit[0]), 3.0) << by_truth[0] << " " << by_fit[0];
  std::printf("recovered fx %.2f fy %.2f cx %.2f cy %.2f, RMS %.3f px, coverage %.2f\n", k(0, 0), k(1, 1), k(0, 2), k(1, 2),
              c.model.avg_reprojection_error, c.coverage);
  if (std::getenv("AUTOSEAL_KEEP_RENDERS") == nullptr) fs::remove_all(dir);
}

}  // namespace

namespace {

// Photos over 1600 px are searched shrunk and the corners refined on the full photo: they must still
// land on the true corners.
TEST(SyntheticViews, CornersOfALargePhotoAreRefinedOnTheFullPhoto) {
  autoseal::test::ChessboardCamera camera;
  camera.camera_matrix = cv::Matx33d(2900.0, 0, 1610.0, 0, 2900.0, 1195.0, 0, 0, 1);
  camera.distortion = (cv::Mat_<double>(1, 5) << -0.12, 0.03, 0, 0, 0);
  camera.image_size = cv::Size(3200, 2400);
  const autoseal::test::ChessboardSpec spec;
  const autoseal::test::ChessboardPose pose = autoseal::test::board_pose(spec, {80, -40, 900}, 25, 15, 5);
  const fs::path file = fs::temp_directory_path() / ("large_view_" + std::to_string(::getpid()) + ".png");
  ASSERT_TRUE(cv::imwrite(file.string(), autoseal::test::render_chessboard(camera, pose, spec, 2)));
  const std::vector<CalibrationView> views = find_board_views({file}, BoardOptions{});
  fs::remove(file);
  ASSERT_TRUE(views[0].used) << views[0].dropped_because;
  std::vector<cv::Point2f> truth;
  cv::projectPoints(board_object_points(BoardOptions{}), pose.rvec, pose.tvec, camera.camera_matrix, camera.distortion, truth);
  std::vector<cv::Point2f> found = views[0].corners;
  // The board is symmetric under a half turn: SB may number it from the other end.
  if (cv::norm(found.front() - truth.front()) > cv::norm(found.back() - truth.front())) std::reverse(found.begin(), found.end());
  double sum = 0, worst = 0;
  for (size_t i = 0; i < truth.size(); ++i) {
    const double e = cv::norm(found[i] - truth[i]);
    sum += e * e;
    worst = std::max(worst, e);
  }
  EXPECT_LT(std::sqrt(sum / static_cast<double>(truth.size())), 0.25);
  EXPECT_LT(worst, 0.5);
}

}  // namespace
