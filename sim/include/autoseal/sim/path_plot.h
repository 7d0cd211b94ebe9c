// sealsim's --plot, in machine mm: the travel (the soft limits' rectangle), the hard stops, the
// four limit switches where they trip, the travel moves (dashed: the carriage while the
// controller homes, jogs or makes a travel move) and the bead path (the planned lattice path
// against the carriage's measured path during jobs), with a legend. PNG (OpenCV, 1000 x 800
// pixels) or SVG (the same size), chosen by the file's extension.
#pragma once

#include <optional>
#include <string>
#include <vector>

namespace autoseal::sim {

struct PlotPoint {
  double x_mm;
  double y_mm;
};

// One limit switch: its name ("X-min") and where it is drawn: the trip point on its own axis,
// the middle of the travel on the other.
struct PlotSwitch {
  std::string name;
  PlotPoint at;
  bool x_axis;  // an X switch (trips on X) or a Y switch
  bool min;     // a min switch (pressed from the + side) or a max switch
};

// The table, machine mm: soft limits [0, travel], the hard stops, the switches.
struct PlotTable {
  double travel_x_mm;
  double travel_y_mm;
  double min_stop_x_mm, max_stop_x_mm, min_stop_y_mm, max_stop_y_mm;
  std::vector<PlotSwitch> switches;
};

inline constexpr int kPlotWidthPx = 1000;
inline constexpr int kPlotHeightPx = 800;

struct PathPlot {
  std::optional<PlotTable> table;                // none: the plant's limits are off
  std::vector<std::vector<PlotPoint>> travel;    // one polyline per travel move, homing or jog
  std::vector<std::vector<PlotPoint>> planned;   // one polyline per job
  std::vector<std::vector<PlotPoint>> executed;  // one polyline per job
};

// Throws std::runtime_error when the file cannot be written or the extension is unknown.
void write_plot(const PathPlot& plot, const std::string& path);

}  // namespace autoseal::sim
