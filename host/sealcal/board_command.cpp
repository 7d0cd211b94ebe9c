// `sealcal board -o board.png|board.pdf [--cols 9 --rows 6 --square 25] [--dpi N]`: the camera
// calibration chessboard (inner corners cols x rows, squares in mm) on a white margin, at true scale.
#include <algorithm>
#include <cstdio>
#include <memory>
#include <string>

#include "autoseal/registration/field_mat_drawing.h"
#include "commands.h"
#include "print_command_common.h"
#include "print_output.h"

namespace autoseal::sealcal {

namespace {

constexpr double kDefaultDpi = 300.0;
constexpr double kMinDpi = 50.0, kMaxDpi = 600.0;
constexpr double kMaxBoardSide = 1000.0;  // mm, margin included
constexpr double kMaxPixels = 200e6;      // a PNG bigger than this is refused (memory)

struct BoardOptions {
  std::string output;
  int cols = 9, rows = 6;  // inner corners
  double square = 25.0;    // mm
  double dpi = kDefaultDpi;
};

// The white margin around the squares: half a square, at least 10 mm (the detector needs a quiet
// border around the outer squares).
double board_margin(double square) { return std::max(10.0, square / 2); }

registration::PrintLayout chessboard_layout(const BoardOptions& o) {
  const double margin = board_margin(o.square);
  registration::PrintLayout layout;
  layout.width = (o.cols + 1) * o.square + 2 * margin;
  layout.height = (o.rows + 1) * o.square + 2 * margin;
  layout.background = 255;
  cv::Mat levels(o.rows + 1, o.cols + 1, CV_8UC1);
  for (int r = 0; r <= o.rows; ++r) {
    for (int c = 0; c <= o.cols; ++c) levels.at<unsigned char>(r, c) = (r + c) % 2 == 0 ? 0 : 255;
  }
  layout.shapes.push_back({margin, margin, (o.cols + 1) * o.square, (o.rows + 1) * o.square, levels});
  return layout;
}

int run_board(const BoardOptions& options, bool dpi_given) {
  const auto format = print_format(options.output);
  if (!format) {
    return usage_error("board", "output " + options.output + ": expected a name ending in .png or .pdf");
  }
  const registration::PrintLayout layout = chessboard_layout(options);
  if (layout.width > kMaxBoardSide || layout.height > kMaxBoardSide) {
    char message[200];
    std::snprintf(message, sizeof message, "a board of %.0f x %.0f mm (margin included): expected at most %.0f mm a side",
                  layout.width, layout.height, kMaxBoardSide);
    return usage_error("board", message);
  }
  std::string bytes;
  std::string summary;
  if (*format == PrintFormat::kPng) {
    const double px_per_mm = options.dpi / 25.4;
    if (layout.width * layout.height * px_per_mm * px_per_mm > kMaxPixels) {
      return usage_error("board", "the PNG would be over 200 megapixels: lower --dpi or make the board smaller");
    }
    bytes = encode_png(registration::rasterize(layout, px_per_mm), options.dpi);
  } else {
    if (dpi_given) {
      return usage_error("board", "--dpi is for PNG output; the PDF is drawn as vector shapes at its true size");
    }
    char title[100];
    std::snprintf(title, sizeof title, "autoseal chessboard %d x %d inner corners, %g mm squares", options.cols,
                  options.rows, options.square);
    bytes = encode_pdf(layout, title);
  }
  summary = text("sealcal board: %s, %d x %d inner corners, %g mm squares, %.0f x %.0f mm\n", options.output.c_str(),
              options.cols, options.rows, options.square, layout.width, layout.height);
  const int written = write_output("board", options.output, bytes);
  if (written == kOk) std::fputs(summary.c_str(), stdout);
  return written;
}

}  // namespace

void add_board_command(CLI::App& app, Command& run) {
  auto options = std::make_shared<BoardOptions>();
  CLI::App* sub = app.add_subcommand("board", "print the camera calibration chessboard at true scale");
  sub->add_option("-o,--output", options->output, "board.png (carries its DPI) or board.pdf (its true page size)")
      ->required();
  sub->add_option("--cols", options->cols, "inner corners along a row (default 9)")->check(CLI::Range(3, 30));
  sub->add_option("--rows", options->rows, "inner corners along a column (default 6)")->check(CLI::Range(3, 30));
  sub->add_option("--square", options->square, "square side, mm (default 25)")->check(CLI::Range(5.0, 100.0));
  CLI::Option* dpi = sub->add_option("--dpi", options->dpi, "PNG resolution, dots per inch (default 300)")
                         ->check(CLI::Range(kMinDpi, kMaxDpi));
  sub->footer(kPrintExitCodesHelp);
  sub->callback([options, dpi, &run] { run = [options, dpi] { return run_board(*options, dpi->count() > 0); }; });
}

}  // namespace autoseal::sealcal
