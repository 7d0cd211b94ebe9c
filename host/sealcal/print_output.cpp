#include "print_output.h"

#include <algorithm>
#include <cmath>
#include <csetjmp>
#include <cstdio>
#include <stdexcept>

#include <cairo-pdf.h>
#include <cairo.h>
#include <png.h>

namespace autoseal::sealcal {

namespace {

constexpr double kPointsPerMm = 72.0 / 25.4;
constexpr double kMarkReach = 4.0;  // mm: how far the tiles' marks reach into the margin

void append_png(png_structp png, png_bytep data, png_size_t length) {
  auto* out = static_cast<std::string*>(png_get_io_ptr(png));
  out->append(reinterpret_cast<const char*>(data), length);
}
void flush_png(png_structp) {}

// libpng reports errors by longjmp: nothing with a destructor lives between setjmp and the end.
bool write_png_rows(std::string* out, const std::vector<png_bytep>& rows, png_uint_32 width, png_uint_32 height,
                    png_uint_32 pixels_per_metre) {
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  if (png == nullptr) return false;
  png_infop info = png_create_info_struct(png);
  if (info == nullptr || setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    return false;
  }
  png_set_write_fn(png, out, append_png, flush_png);
  png_set_IHDR(png, info, width, height, 8, PNG_COLOR_TYPE_GRAY, PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT,
               PNG_FILTER_TYPE_DEFAULT);
  png_set_pHYs(png, info, pixels_per_metre, pixels_per_metre, PNG_RESOLUTION_METER);
  png_write_info(png, info);
  png_write_image(png, const_cast<png_bytepp>(rows.data()));
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  return true;
}

cairo_status_t append_pdf(void* closure, const unsigned char* data, unsigned int length) {
  static_cast<std::string*>(closure)->append(reinterpret_cast<const char*>(data), length);
  return CAIRO_STATUS_SUCCESS;
}

void set_grey(cairo_t* cr, unsigned char level) {
  const double v = level / 255.0;
  cairo_set_source_rgb(cr, v, v, v);
}

// Draws the layout in layout mm (the caller's transform maps mm to the page). Each shape: its
// rectangle in its darkest level, then, per other level, all its cells of that level as one path
// filled once (so abutting cells show no seams in a viewer).
void draw_layout(cairo_t* cr, const registration::PrintLayout& layout) {
  set_grey(cr, layout.background);
  cairo_rectangle(cr, 0, 0, layout.width, layout.height);
  cairo_fill(cr);
  for (const registration::PrintShape& shape : layout.shapes) {
    double lowest = 0, highest = 0;
    cv::minMaxLoc(shape.levels, &lowest, &highest);
    const auto base = static_cast<unsigned char>(lowest);
    set_grey(cr, base);
    cairo_rectangle(cr, shape.x, shape.y, shape.width, shape.height);
    cairo_fill(cr);
    const double cell_w = shape.width / shape.levels.cols;
    const double cell_h = shape.height / shape.levels.rows;
    std::vector<unsigned char> levels(shape.levels.begin<unsigned char>(), shape.levels.end<unsigned char>());
    std::sort(levels.begin(), levels.end());
    levels.erase(std::unique(levels.begin(), levels.end()), levels.end());
    for (const unsigned char level : levels) {
      if (level == base) continue;
      for (int r = 0; r < shape.levels.rows; ++r) {
        for (int c = 0; c < shape.levels.cols;) {
          if (shape.levels.at<unsigned char>(r, c) != level) {
            ++c;
            continue;
          }
          int end = c;
          while (end < shape.levels.cols && shape.levels.at<unsigned char>(r, end) == level) ++end;
          cairo_rectangle(cr, shape.x + c * cell_w, shape.y + r * cell_h, (end - c) * cell_w, cell_h);
          c = end;
        }
      }
      set_grey(cr, level);
      cairo_fill(cr);
    }
  }
}

// A PDF being written to memory; finish() returns its bytes or throws with cairo's reason.
class PdfDocument {
 public:
  PdfDocument(double width_mm, double height_mm, const std::string& title)
      : surface_(cairo_pdf_surface_create_for_stream(append_pdf, &bytes_, width_mm * kPointsPerMm,
                                                     height_mm * kPointsPerMm)),
        cr_(cairo_create(surface_)) {
    cairo_pdf_surface_set_metadata(surface_, CAIRO_PDF_METADATA_TITLE, title.c_str());
    cairo_pdf_surface_set_metadata(surface_, CAIRO_PDF_METADATA_CREATOR, "autoseal sealcal");
    cairo_scale(cr_, kPointsPerMm, kPointsPerMm);  // draw in mm
  }
  ~PdfDocument() {
    cairo_destroy(cr_);
    cairo_surface_destroy(surface_);
  }
  PdfDocument(const PdfDocument&) = delete;
  PdfDocument& operator=(const PdfDocument&) = delete;
  cairo_t* cr() { return cr_; }
  std::string finish() {
    cairo_surface_finish(surface_);
    const cairo_status_t status = cairo_surface_status(surface_);
    if (status != CAIRO_STATUS_SUCCESS) {
      throw std::runtime_error(std::string("cairo could not make the PDF: ") + cairo_status_to_string(status));
    }
    return std::move(bytes_);
  }

 private:
  std::string bytes_;
  cairo_surface_t* surface_;
  cairo_t* cr_;
};

// n tiles of `tile` mm along a layout `length` mm long, at least kMinTileOverlap shared.
int tiles_needed(double length, double tile) {
  if (tile >= length) return 1;
  return static_cast<int>(std::ceil((length - kMinTileOverlap) / (tile - kMinTileOverlap) - 1e-9));
}

std::vector<double> tile_starts(double length, double tile, int n) {
  std::vector<double> starts;
  for (int i = 0; i < n; ++i) starts.push_back(n == 1 ? 0.0 : i * (length - tile) / (n - 1));
  return starts;
}

void line(cairo_t* cr, double x0, double y0, double x1, double y1) {
  cairo_move_to(cr, x0, y0);
  cairo_line_to(cr, x1, y1);
  cairo_stroke(cr);
}

}  // namespace

std::string encode_png(const cv::Mat& gray, double dpi) {
  CV_Assert(gray.type() == CV_8UC1 && !gray.empty() && dpi > 0);
  std::vector<png_bytep> rows(static_cast<size_t>(gray.rows));
  for (int r = 0; r < gray.rows; ++r) rows[static_cast<size_t>(r)] = const_cast<png_bytep>(gray.ptr<unsigned char>(r));
  std::string out;
  const auto ppm = static_cast<png_uint_32>(std::lround(dpi / 0.0254));
  if (!write_png_rows(&out, rows, static_cast<png_uint_32>(gray.cols), static_cast<png_uint_32>(gray.rows), ppm)) {
    throw std::runtime_error("libpng could not encode the image");
  }
  return out;
}

TilePlan plan_tiles(double layout_width, double layout_height, const Paper& paper) {
  TilePlan best;
  for (const bool landscape : {false, true}) {
    TilePlan plan;
    plan.page_width = landscape ? paper.height : paper.width;
    plan.page_height = landscape ? paper.width : paper.height;
    const double area_w = plan.page_width - 2 * kTileMargin;
    const double area_h = plan.page_height - 2 * kTileMargin;
    plan.tile_width = std::min(area_w, layout_width);
    plan.tile_height = std::min(area_h, layout_height);
    plan.col_x = tile_starts(layout_width, plan.tile_width, tiles_needed(layout_width, area_w));
    plan.row_y = tile_starts(layout_height, plan.tile_height, tiles_needed(layout_height, area_h));
    if (best.col_x.empty() || plan.pages() < best.pages()) best = plan;
  }
  return best;
}

std::string encode_pdf(const registration::PrintLayout& layout, const std::string& title) {
  PdfDocument pdf(layout.width, layout.height, title);
  draw_layout(pdf.cr(), layout);
  cairo_show_page(pdf.cr());
  return pdf.finish();
}

std::string encode_tiled_pdf(const registration::PrintLayout& layout, const TilePlan& plan,
                             const std::string& title) {
  PdfDocument pdf(plan.page_width, plan.page_height, title);
  cairo_t* cr = pdf.cr();
  const int rows = static_cast<int>(plan.row_y.size());
  const int cols = static_cast<int>(plan.col_x.size());
  const double m = kTileMargin;
  const double w = plan.tile_width, h = plan.tile_height;
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      const double x0 = plan.col_x[static_cast<size_t>(c)], y0 = plan.row_y[static_cast<size_t>(r)];
      // The tile: the layout's [x0, x0 + w] x [y0, y0 + h] at the page's (m, m).
      cairo_save(cr);
      cairo_rectangle(cr, m, m, w, h);
      cairo_clip(cr);
      cairo_translate(cr, m - x0, m - y0);
      draw_layout(cr, layout);
      cairo_restore(cr);

      // Marks in the margin, in its inner part (kMarkReach mm beside the printed area; a printer's
      // unprintable edge is outside it), and the label in its outer part.
      cairo_set_source_rgb(cr, 0, 0, 0);
      const double near = 0.5, far = 0.5 + kMarkReach;
      const double right = m + w, bottom = m + h;
      // Crop marks: short lines continuing the printed area's edges.
      cairo_set_line_width(cr, 0.2);
      for (const double x : {m, right}) {
        line(cr, x, m - far, x, m - near);
        line(cr, x, bottom + near, x, bottom + far);
      }
      for (const double y : {m, bottom}) {
        line(cr, m - far, y, m - near, y);
        line(cr, right + near, y, right + far, y);
      }
      // Where to cut and join: the middle of each overlap with a neighbour, thick ticks on both
      // pages (the same place in the layout on each); the overlap's other end a thin tick.
      auto vertical_ticks = [&](double layout_x, double width) {
        cairo_set_line_width(cr, width);
        const double x = m + layout_x - x0;
        line(cr, x, m - far, x, m - near);
        line(cr, x, bottom + near, x, bottom + far);
      };
      auto horizontal_ticks = [&](double layout_y, double width) {
        cairo_set_line_width(cr, width);
        const double y = m + layout_y - y0;
        line(cr, m - far, y, m - near, y);
        line(cr, right + near, y, right + far, y);
      };
      for (int k = 0; k + 1 < cols; ++k) {
        const double lo = plan.col_x[static_cast<size_t>(k + 1)], hi = plan.col_x[static_cast<size_t>(k)] + w;
        if (k == c || k + 1 == c) {
          vertical_ticks((lo + hi) / 2, 0.6);
          vertical_ticks(k == c ? lo : hi, 0.2);
        }
      }
      for (int k = 0; k + 1 < rows; ++k) {
        const double lo = plan.row_y[static_cast<size_t>(k + 1)], hi = plan.row_y[static_cast<size_t>(k)] + h;
        if (k == r || k + 1 == r) {
          horizontal_ticks((lo + hi) / 2, 0.6);
          horizontal_ticks(k == r ? lo : hi, 0.2);
        }
      }
      char label[256];
      std::snprintf(label, sizeof label,
                    "%s  r%dc%d (row %d/%d, column %d/%d)  print at 100 %%; cut on the thick ticks, join onto "
                    "the next page's",
                    title.c_str(), r + 1, c + 1, r + 1, rows, c + 1, cols);
      cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
      cairo_set_font_size(cr, 2.5);
      cairo_move_to(cr, m + 2.0, m - far - 0.8);
      cairo_show_text(cr, label);
      std::snprintf(label, sizeof label, "r%dc%d", r + 1, c + 1);
      cairo_set_font_size(cr, 3.5);
      cairo_move_to(cr, m + 2.0, bottom + far + 3.0);
      cairo_show_text(cr, label);
      cairo_show_page(cr);
    }
  }
  return pdf.finish();
}

}  // namespace autoseal::sealcal
