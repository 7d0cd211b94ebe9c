// What `sealcal mat` and `sealcal board` write: a PrintLayout as a PNG that carries its resolution
// (pHYs) or as a PDF of its true size (one page, or tiled over A4/A3 pages with overlap and cut
// marks for printers that cannot print it whole). Both are built in memory, then written atomically.
#ifndef AUTOSEAL_SEALCAL_PRINT_OUTPUT_H
#define AUTOSEAL_SEALCAL_PRINT_OUTPUT_H

#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "autoseal/registration/field_mat_drawing.h"

namespace autoseal::sealcal {

// An 8-bit grey image as PNG bytes whose pHYs chunk says `dpi` (as pixels per metre, rounded).
std::string encode_png(const cv::Mat& gray, double dpi);

// A paper size for tiling, mm (portrait: width < height).
struct Paper {
  const char* name;
  double width, height;
};
inline constexpr Paper kA4{"A4", 210.0, 297.0};
inline constexpr Paper kA3{"A3", 297.0, 420.0};

// How a layout is split over pages: the printed area of each page is its paper less kTileMargin
// on every side; neighbouring tiles share at least kMinTileOverlap of the layout.
inline constexpr double kTileMargin = 10.0;      // mm, blank paper for the printer's edge, marks, label
inline constexpr double kMinTileOverlap = 10.0;  // mm
struct TilePlan {
  double page_width = 0, page_height = 0;  // mm, the paper as laid (portrait or landscape)
  double tile_width = 0, tile_height = 0;  // mm of the layout each page prints (at most the printed area)
  std::vector<double> col_x, row_y;        // each column's / row's left / top edge in the layout, mm
  int pages() const { return static_cast<int>(col_x.size() * row_y.size()); }
};
// Portrait or landscape, whichever needs fewer pages (portrait on a tie); tiles spread evenly.
TilePlan plan_tiles(double layout_width, double layout_height, const Paper& paper);

// The layout as a one-page PDF of its size (points = mm / 25.4 * 72), drawn as vector shapes.
std::string encode_pdf(const registration::PrintLayout& layout, const std::string& title);
// The layout tiled per `plan`, one page per tile (row by row), each with its label (r<row>c<col>),
// crop marks at its printed area's corners and ticks in the margin where it is to be cut and joined.
std::string encode_tiled_pdf(const registration::PrintLayout& layout, const TilePlan& plan,
                             const std::string& title);

}  // namespace autoseal::sealcal

#endif  // AUTOSEAL_SEALCAL_PRINT_OUTPUT_H
