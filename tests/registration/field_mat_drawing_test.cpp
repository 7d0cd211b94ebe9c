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
#include "mat_markers_check.h"

namespace reg = autoseal::registration;

namespace {

class FieldMatDrawingTest : public ::testing::TestWithParam<double> {};

TEST_P(FieldMatDrawingTest, ArucoFindsIdsZeroToThreeAtMarkerCorners) {
  const double s = GetParam();
  const cv::Mat mat = reg::draw_field_mat(s);
  ASSERT_EQ(mat.type(), CV_8UC1);
  EXPECT_EQ(mat.cols, static_cast<int>(std::lround(500 * s)));
  EXPECT_EQ(mat.rows, static_cast<int>(std::lround(400 * s)));

  reg::testing::expect_mat_markers_where_drawn(mat, s, "the drawing at " + std::to_string(s) + " px/mm");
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
