// draw_field_mat: ArUco finds exactly the mat's four markers on the drawing, each corner where
// marker_corners() puts it, at print and at photo-like resolutions.
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/aruco.hpp>

#include "autoseal/registration/field_mat.h"
#include "autoseal/registration/field_mat_drawing.h"

namespace reg = autoseal::registration;

namespace {

class FieldMatDrawingTest : public ::testing::TestWithParam<double> {};

TEST_P(FieldMatDrawingTest, ArucoFindsIdsZeroToThreeAtMarkerCorners) {
  const double s = GetParam();
  const cv::Mat mat = reg::draw_field_mat(s);
  ASSERT_EQ(mat.type(), CV_8UC1);
  EXPECT_EQ(mat.cols, static_cast<int>(std::lround(500 * s)));
  EXPECT_EQ(mat.rows, static_cast<int>(std::lround(400 * s)));

  const auto dictionary = cv::aruco::getPredefinedDictionary(cv::aruco::DICT_4X4_50);
  auto params = cv::aruco::DetectorParameters::create();
  params->cornerRefinementMethod = cv::aruco::CORNER_REFINE_SUBPIX;
  // The white square's edge is 5 mm (0.035 of the marker's perimeter) from the marker's: with OpenCV
  // 4.6's default minMarkerDistanceRate (0.05) the two squares are one group of candidates, the
  // bigger (white) one is kept and the marker lost (ids 0 and 3 at 150 DPI). Below 0.035 they are
  // told apart; at 0.02 the same marker found at two thresholds is not merged (each id twice).
  params->minMarkerDistanceRate = 0.025;
  std::vector<std::vector<cv::Point2f>> corners, rejected;
  std::vector<int> ids;
  cv::aruco::detectMarkers(mat, dictionary, corners, ids, params, rejected);

  std::vector<int> sorted = ids;
  std::sort(sorted.begin(), sorted.end());
  ASSERT_EQ(sorted, (std::vector<int>{0, 1, 2, 3}));
  for (size_t k = 0; k < ids.size(); ++k) {
    const auto expected = reg::marker_corners(ids[k]);
    for (size_t c = 0; c < 4; ++c) {
      const cv::Point2d want = reg::field_to_mat_pixel({expected[c].x, expected[c].y}, s);
      EXPECT_NEAR(corners[k][c].x, want.x, 0.5) << "id " << ids[k] << " corner " << c << " at " << s << " px/mm";
      EXPECT_NEAR(corners[k][c].y, want.y, 0.5) << "id " << ids[k] << " corner " << c << " at " << s << " px/mm";
    }
  }
}

// 150 DPI (a fraction of a pixel per cell edge) and 2.5 px/mm (cells of 15 px, photo-like).
INSTANTIATE_TEST_SUITE_P(Resolutions, FieldMatDrawingTest, ::testing::Values(150 / 25.4, 2.5));

TEST(FieldMatDrawing, ColoursAndBorderWhereFieldMatSaysAtTwoPxPerMm) {
  const double s = 2.0;
  const cv::Mat mat = reg::draw_field_mat(s);
  auto at = [&](double x, double y) {
    const cv::Point2d p = reg::field_to_mat_pixel({x, y}, s);
    return static_cast<int>(mat.at<unsigned char>(static_cast<int>(std::lround(p.y)), static_cast<int>(std::lround(p.x))));
  };
  EXPECT_EQ(at(200, -150), reg::FieldMatDrawing::kBackground);  // the field's middle
  EXPECT_EQ(at(-45, -150), reg::FieldMatDrawing::kBackground);  // the margin beside it
  // The border line is 1 mm wide centred on the field's edge: at 2 px/mm two pixels, each half light.
  const cv::Point2d left = reg::field_to_mat_pixel({0.0, -150.0}, s);
  const int row = static_cast<int>(std::lround(left.y));
  EXPECT_EQ(mat.at<unsigned char>(row, static_cast<int>(std::lround(left.x - 0.5))), reg::FieldMatDrawing::kBorderLine);
  EXPECT_EQ(mat.at<unsigned char>(row, static_cast<int>(std::lround(left.x + 0.5))), reg::FieldMatDrawing::kBorderLine);
  EXPECT_EQ(at(200, 0.0 + 1.0), reg::FieldMatDrawing::kBackground);
  EXPECT_EQ(at(200, -300.0), reg::FieldMatDrawing::kBorderLine);
  EXPECT_EQ(at(400.0, -150), reg::FieldMatDrawing::kBorderLine);
  // The white margin around marker 0 (2 mm outside its black square) and its black border cell.
  EXPECT_EQ(at(-25 - 20, 25), reg::FieldMatDrawing::kWhite);
  EXPECT_EQ(at(-25 - 15, 25), reg::FieldMatDrawing::kBlack);
  EXPECT_EQ(at(-25, 25 + 24), reg::FieldMatDrawing::kBackground);
}

TEST(FieldMatDrawing, RefusesResolutionsOutOfRange) {
  EXPECT_THROW(reg::draw_field_mat(0.0), std::invalid_argument);
  EXPECT_THROW(reg::draw_field_mat(-3.0), std::invalid_argument);
  EXPECT_THROW(reg::draw_field_mat(100.0), std::invalid_argument);
  EXPECT_THROW(reg::draw_field_mat(std::nan("")), std::invalid_argument);
}

}  // namespace
