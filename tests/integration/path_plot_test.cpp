// sealsim's --plot writer on its own (sim/src/path_plot.cpp): a table with its travel, stops and
// switches, a homing and a travel move, a job's planned and executed bead path; the PNG's size and
// the SVG's parts. tests/integration's sealsim runs check it through the binary; the figure was
// checked by eye (docs/architecture.md, sealsim).
#include <unistd.h>

#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "autoseal/sim/path_plot.h"

namespace {

using autoseal::sim::PathPlot;
using autoseal::sim::PlotTable;

std::string temp_path(const std::string& name) {
  return std::string(::testing::TempDir()) + "/autoseal_plot_" + std::to_string(getpid()) + "_" + name;
}

PathPlot sample_plot() {
  PathPlot plot;
  PlotTable t{500, 400, -8, 508, -8, 408, {}};
  t.switches = {{"X-min", {-2, 200}, true, true},
                {"X-max", {502, 200}, true, false},
                {"Y-min", {250, -2}, false, true},
                {"Y-max", {250, 402}, false, false}};
  plot.table = t;
  // Homing from (250, 200): Y to its switch and back to 0, then X; then a travel move to the start.
  plot.travel = {{{250, 200}, {250, -2}, {250, 3}, {250, -2}, {250, 0}},
                 {{250, 0}, {-2, 0}, {3, 0}, {-2, 0}, {0, 0}},
                 {{0, 0}, {100, 150}}};
  plot.planned = {{{100, 150}, {200, 150}, {200, 50}, {100, 50}, {100, 150}}};
  plot.executed = {{{100, 150}, {199.9, 150.1}, {200.1, 50}, {100, 49.9}, {100, 150}}};
  return plot;
}

TEST(PathPlot, PngIsTheDocumentedSize) {
  const std::string png = temp_path("sample.png");
  autoseal::sim::write_plot(sample_plot(), png);
  std::ifstream in(png, std::ios::binary);
  unsigned char b[24] = {};
  ASSERT_TRUE(in.read(reinterpret_cast<char*>(b), sizeof b));
  EXPECT_EQ(b[1], 'P');
  const uint32_t w = (uint32_t{b[16]} << 24) | (uint32_t{b[17]} << 16) | (uint32_t{b[18]} << 8) | b[19];
  const uint32_t h = (uint32_t{b[20]} << 24) | (uint32_t{b[21]} << 16) | (uint32_t{b[22]} << 8) | b[23];
  EXPECT_EQ(w, static_cast<uint32_t>(autoseal::sim::kPlotWidthPx));
  EXPECT_EQ(h, static_cast<uint32_t>(autoseal::sim::kPlotHeightPx));
}

TEST(PathPlot, SvgHasTheTableTheDashedTravelMovesAndTheBead) {
  const std::string svg = temp_path("sample.svg");
  autoseal::sim::write_plot(sample_plot(), svg);
  std::ifstream in(svg);
  std::ostringstream buffer;
  buffer << in.rdbuf();
  const std::string text = buffer.str();
  for (const char* name : {">X-min<", ">X-max<", ">Y-min<", ">Y-max<"}) {
    EXPECT_NE(text.find(name), std::string::npos) << name;
  }
  // The stops' outline, three travel moves and two legend entries are dashed.
  size_t dashed = 0;
  for (size_t at = text.find("stroke-dasharray"); at != std::string::npos;
       at = text.find("stroke-dasharray", at + 1)) {
    ++dashed;
  }
  EXPECT_EQ(dashed, 1u + 3u + 2u);
  EXPECT_NE(text.find("bead path: planned (lattice targets)"), std::string::npos);
}

TEST(PathPlot, UnknownExtensionIsRefused) {
  EXPECT_THROW(autoseal::sim::write_plot(sample_plot(), temp_path("plot.jpg")), std::runtime_error);
}

}  // namespace
