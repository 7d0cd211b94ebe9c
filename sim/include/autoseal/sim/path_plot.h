// sealsim's --plot: the planned lattice path against the carriage's measured path, in mm, with a
// legend. PNG (OpenCV) or SVG, chosen by the file's extension.
#pragma once

#include <string>
#include <vector>

namespace autoseal::sim {

struct PlotPoint {
  double x_mm;
  double y_mm;
};

struct PathPlot {
  std::vector<std::vector<PlotPoint>> planned;   // one polyline per job
  std::vector<std::vector<PlotPoint>> executed;  // one polyline per job
};

// Throws std::runtime_error when the file cannot be written or the extension is unknown.
void write_plot(const PathPlot& plot, const std::string& path);

}  // namespace autoseal::sim
