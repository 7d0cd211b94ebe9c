// `sealcal mat -o mat.png|mat.pdf [--dpi N] [--tile a4|a3]`: the field mat at true scale, whole or
// tiled over A4/A3 pages (PDF only).
#include <cctype>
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

struct MatOptions {
  std::string output;
  double dpi = kDefaultDpi;
  std::string tile;
};

int run_mat(const MatOptions& options, bool dpi_given) {
  const auto format = print_format(options.output);
  if (!format) {
    return usage_error("mat", "output " + options.output + ": expected a name ending in .png or .pdf");
  }
  const registration::PrintLayout layout = registration::field_mat_layout();
  std::string tile = options.tile;
  for (char& ch : tile) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  std::string bytes;
  std::string summary;
  if (*format == PrintFormat::kPng) {
    if (!tile.empty()) {
      return usage_error("mat", "--tile makes a PDF (one page per sheet): use -o NAME.pdf, or print the PNG whole");
    }
    bytes = encode_png(registration::rasterize(layout, options.dpi / 25.4), options.dpi);
    summary = text("sealcal mat: %s, %.0f x %.0f mm at %g dpi\n", options.output.c_str(), layout.width, layout.height,
                options.dpi);
  } else {
    if (dpi_given) {
      return usage_error("mat", "--dpi is for PNG output; the PDF is drawn as vector shapes at its true size");
    }
    const std::string title = "autoseal field mat 500 x 400 mm";
    if (tile.empty()) {
      bytes = encode_pdf(layout, title);
      summary = text("sealcal mat: %s, one %.0f x %.0f mm page\n", options.output.c_str(), layout.width, layout.height);
    } else {
      const Paper& paper = tile == "a4" ? kA4 : kA3;
      const TilePlan plan = plan_tiles(layout.width, layout.height, paper);
      bytes = encode_tiled_pdf(layout, plan, title);
      summary = text("sealcal mat: %s, %d %s %s pages (%zu rows x %zu columns)\n", options.output.c_str(), plan.pages(),
                  paper.name, plan.page_width > plan.page_height ? "landscape" : "portrait", plan.row_y.size(),
                  plan.col_x.size());
    }
  }
  const int written = write_output("mat", options.output, bytes);
  if (written == kOk) std::fputs(summary.c_str(), stdout);
  return written;
}

}  // namespace

void add_mat_command(CLI::App& app, Command& run) {
  auto options = std::make_shared<MatOptions>();
  CLI::App* sub = app.add_subcommand("mat", "print the field mat (500 x 400 mm, four ArUco markers) at true scale");
  sub->add_option("-o,--output", options->output, "mat.png (carries its DPI) or mat.pdf (its true page size)")
      ->required();
  CLI::Option* dpi = sub->add_option("--dpi", options->dpi, "PNG resolution, dots per inch (default 300)")
                         ->check(CLI::Range(kMinDpi, kMaxDpi));
  sub->add_option("--tile", options->tile,
                  "split the PDF over A4 or A3 pages (overlapping, with cut marks and page labels)")
      ->check(CLI::IsMember({"a4", "a3"}, CLI::ignore_case));
  sub->footer(kPrintExitCodesHelp);
  sub->callback([options, dpi, &run] { run = [options, dpi] { return run_mat(*options, dpi->count() > 0); }; });
}

}  // namespace autoseal::sealcal
