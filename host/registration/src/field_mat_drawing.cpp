#include "autoseal/registration/field_mat_drawing.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include <opencv2/aruco.hpp>

#include "autoseal/registration/field_mat.h"

namespace autoseal::registration {

namespace {

// How much of pixel `index` ([index, index + 1) in edge coordinates) the interval [a, b) covers.
double coverage(int index, double a, double b) {
  return std::clamp(std::min(b, index + 1.0) - std::max(a, static_cast<double>(index)), 0.0, 1.0);
}

// Paints a grid of cols x rows cells, cell (c, r) of grey level levels(r, c), over the rectangle
// [x0, x1) x [y0, y1) in edge coordinates (pixel (c, r) spans [c, c + 1) x [r, r + 1)). A pixel gets
// the area-weighted mean of what covers it: the cells it overlaps and, for the part outside the
// grid, what was there before.
void paint_grid(cv::Mat& image, double x0, double y0, double x1, double y1, const cv::Mat& levels) {
  const int cols = levels.cols;
  const int rows = levels.rows;
  const double cell_w = (x1 - x0) / cols;
  const double cell_h = (y1 - y0) / rows;
  const int c_begin = std::max(0, static_cast<int>(std::floor(x0)));
  const int c_end = std::min(image.cols, static_cast<int>(std::ceil(x1)));
  const int r_begin = std::max(0, static_cast<int>(std::floor(y0)));
  const int r_end = std::min(image.rows, static_cast<int>(std::ceil(y1)));
  if (c_begin >= c_end || r_begin >= r_end) return;
  // Per pixel column, the coverage by each cell column (separable: the cells are axis-aligned).
  cv::Mat wx(c_end - c_begin, cols, CV_64F);
  for (int c = c_begin; c < c_end; ++c) {
    for (int j = 0; j < cols; ++j) {
      wx.at<double>(c - c_begin, j) = coverage(c, x0 + j * cell_w, x0 + (j + 1) * cell_w);
    }
  }
  cv::Mat wy(r_end - r_begin, rows, CV_64F);
  for (int r = r_begin; r < r_end; ++r) {
    for (int i = 0; i < rows; ++i) {
      wy.at<double>(r - r_begin, i) = coverage(r, y0 + i * cell_h, y0 + (i + 1) * cell_h);
    }
  }
  cv::Mat level64;
  levels.convertTo(level64, CV_64F);
  const cv::Mat painted = wy * level64 * wx.t();  // sum over cells of coverage * level
  cv::Mat sum_x, sum_y;
  cv::reduce(wx, sum_x, 1, cv::REDUCE_SUM);  // (c_end - c_begin) x 1
  cv::reduce(wy, sum_y, 1, cv::REDUCE_SUM);
  for (int r = r_begin; r < r_end; ++r) {
    auto* row = image.ptr<unsigned char>(r);
    for (int c = c_begin; c < c_end; ++c) {
      const double covered = sum_y.at<double>(r - r_begin) * sum_x.at<double>(c - c_begin);
      const double value = row[c] * (1.0 - covered) + painted.at<double>(r - r_begin, c - c_begin);
      row[c] = cv::saturate_cast<unsigned char>(value);
    }
  }
}

void check_scale(double px_per_mm) {
  if (!(px_per_mm >= FieldMatDrawing::kMinPxPerMm && px_per_mm <= FieldMatDrawing::kMaxPxPerMm)) {
    throw std::invalid_argument("resolution " + std::to_string(px_per_mm) + " px/mm: expected " +
                                std::to_string(FieldMatDrawing::kMinPxPerMm) + " to " +
                                std::to_string(FieldMatDrawing::kMaxPxPerMm));
  }
}

// A field-frame rectangle [x_lo, x_hi] x [y_lo, y_hi] mm as a shape on the mat's page.
PrintShape mat_shape(double x_lo, double y_lo, double x_hi, double y_hi, cv::Mat levels) {
  return {x_lo - FieldMat::kMinX, FieldMat::kMaxY - y_hi, x_hi - x_lo, y_hi - y_lo, std::move(levels)};
}

cv::Mat plain(unsigned char level) { return cv::Mat(1, 1, CV_8UC1, cv::Scalar(level)); }

}  // namespace

cv::Mat rasterize(const PrintLayout& layout, double px_per_mm) {
  check_scale(px_per_mm);
  const double s = px_per_mm;
  cv::Mat image(static_cast<int>(std::lround(layout.height * s)), static_cast<int>(std::lround(layout.width * s)),
                CV_8UC1, cv::Scalar(layout.background));
  for (const PrintShape& shape : layout.shapes) {
    paint_grid(image, shape.x * s, shape.y * s, (shape.x + shape.width) * s, (shape.y + shape.height) * s,
               shape.levels);
  }
  return image;
}

PrintLayout field_mat_layout() {
  PrintLayout layout;
  layout.width = FieldMat::kMaxX - FieldMat::kMinX;
  layout.height = FieldMat::kMaxY - FieldMat::kMinY;
  layout.background = FieldMatDrawing::kBackground;

  // The field's border: four strips centred on its edges.
  const double w = FieldMatDrawing::kBorderLineWidth / 2;
  const double fx0 = 0.0, fx1 = FieldMat::kFieldWidth, fy0 = -FieldMat::kFieldHeight, fy1 = 0.0;
  const cv::Mat line = plain(FieldMatDrawing::kBorderLine);
  layout.shapes.push_back(mat_shape(fx0 - w, fy1 - w, fx1 + w, fy1 + w, line));  // top
  layout.shapes.push_back(mat_shape(fx0 - w, fy0 - w, fx1 + w, fy0 + w, line));  // bottom
  layout.shapes.push_back(mat_shape(fx0 - w, fy0 + w, fx0 + w, fy1 - w, line));  // left
  layout.shapes.push_back(mat_shape(fx1 - w, fy0 + w, fx1 + w, fy1 - w, line));  // right

  const cv::Ptr<cv::aruco::Dictionary> dictionary = cv::aruco::getPredefinedDictionary(
      static_cast<cv::aruco::PREDEFINED_DICTIONARY_NAME>(FieldMat::kDictionary));
  const int cells = static_cast<int>(std::lround(FieldMat::kMarkerSide / FieldMat::kMarkerCell));
  for (int id = 0; id < FieldMat::kMarkerCount; ++id) {
    const double cx = FieldMat::kMarkerCentre[static_cast<size_t>(id)][0];
    const double cy = FieldMat::kMarkerCentre[static_cast<size_t>(id)][1];
    const double m = FieldMat::kMarkerMargin / 2;
    layout.shapes.push_back(mat_shape(cx - m, cy - m, cx + m, cy + m, plain(FieldMatDrawing::kWhite)));
    // drawMarker at one pixel per cell gives the marker's cells (row 0 its top, black 0, white 255),
    // laid over the exact square marker_corners() names.
    cv::Mat pattern;
    cv::aruco::drawMarker(dictionary, id, cells, pattern, 1);
    CV_Assert(pattern.type() == CV_8UC1 && pattern.rows == cells && pattern.cols == cells);
    cv::Mat levels(cells, cells, CV_8UC1);
    for (int r = 0; r < cells; ++r) {
      for (int c = 0; c < cells; ++c) {
        levels.at<unsigned char>(r, c) =
            pattern.at<unsigned char>(r, c) > 127 ? FieldMatDrawing::kWhite : FieldMatDrawing::kBlack;
      }
    }
    const std::array<cv::Point3d, 4> corners = marker_corners(id);  // 0 top-left, 2 bottom-right
    layout.shapes.push_back(mat_shape(corners[0].x, corners[2].y, corners[2].x, corners[0].y, levels));
  }
  return layout;
}

cv::Size field_mat_image_size(double px_per_mm) {
  check_scale(px_per_mm);
  return {static_cast<int>(std::lround((FieldMat::kMaxX - FieldMat::kMinX) * px_per_mm)),
          static_cast<int>(std::lround((FieldMat::kMaxY - FieldMat::kMinY) * px_per_mm))};
}

cv::Point2d field_to_mat_pixel(cv::Point2d field_mm, double px_per_mm) {
  return {(field_mm.x - FieldMat::kMinX) * px_per_mm - 0.5, (FieldMat::kMaxY - field_mm.y) * px_per_mm - 0.5};
}

cv::Mat draw_field_mat(double px_per_mm) {
  cv::Mat image = rasterize(field_mat_layout(), px_per_mm);
  CV_Assert(image.size() == field_mat_image_size(px_per_mm));
  return image;
}

}  // namespace autoseal::registration
