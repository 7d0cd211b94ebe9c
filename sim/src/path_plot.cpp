#include "autoseal/sim/path_plot.h"

#include <algorithm>
#include <fstream>
#include <limits>
#include <stdexcept>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace autoseal::sim {

namespace {

struct Frame {
  double min_x, max_x, min_y, max_y, scale;
  int width, height, margin;
  double px(double x) const { return margin + (x - min_x) * scale; }
  double py(double y) const { return height - margin - (y - min_y) * scale; }  // Y up
};

Frame fit(const PathPlot& plot) {
  Frame f{std::numeric_limits<double>::max(), std::numeric_limits<double>::lowest(),
          std::numeric_limits<double>::max(), std::numeric_limits<double>::lowest(), 1, 1000, 800, 60};
  for (const auto* set : {&plot.planned, &plot.executed}) {
    for (const auto& line : *set) {
      for (const PlotPoint& p : line) {
        f.min_x = std::min(f.min_x, p.x_mm);
        f.max_x = std::max(f.max_x, p.x_mm);
        f.min_y = std::min(f.min_y, p.y_mm);
        f.max_y = std::max(f.max_y, p.y_mm);
      }
    }
  }
  if (f.min_x > f.max_x) f.min_x = f.max_x = f.min_y = f.max_y = 0;
  const double span_x = std::max(f.max_x - f.min_x, 1.0);
  const double span_y = std::max(f.max_y - f.min_y, 1.0);
  f.scale = std::min((f.width - 2 * f.margin) / span_x, (f.height - 2 * f.margin) / span_y);
  return f;
}

void write_png(const PathPlot& plot, const std::string& path) {
  const Frame f = fit(plot);
  cv::Mat image(f.height, f.width, CV_8UC3, cv::Scalar(255, 255, 255));
  auto draw = [&](const std::vector<std::vector<PlotPoint>>& lines, const cv::Scalar& color, int w) {
    for (const auto& line : lines) {
      std::vector<cv::Point> pts;
      for (const PlotPoint& p : line) {
        pts.emplace_back(static_cast<int>(f.px(p.x_mm)), static_cast<int>(f.py(p.y_mm)));
      }
      if (pts.size() >= 2) cv::polylines(image, pts, false, color, w, cv::LINE_AA);
    }
  };
  const cv::Scalar planned(200, 120, 0), executed(0, 0, 220);
  draw(plot.planned, planned, 3);
  draw(plot.executed, executed, 1);
  cv::line(image, {20, 20}, {60, 20}, planned, 3);
  cv::putText(image, "planned (lattice targets)", {70, 26}, cv::FONT_HERSHEY_SIMPLEX, 0.55, {0, 0, 0}, 1);
  cv::line(image, {20, 45}, {60, 45}, executed, 1);
  cv::putText(image, "executed (measured carriage)", {70, 51}, cv::FONT_HERSHEY_SIMPLEX, 0.55, {0, 0, 0}, 1);
  if (!cv::imwrite(path, image)) throw std::runtime_error("cannot write plot " + path);
}

void write_svg(const PathPlot& plot, const std::string& path) {
  const Frame f = fit(plot);
  std::ofstream out(path);
  if (!out) throw std::runtime_error("cannot write plot " + path);
  out << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << f.width << "\" height=\"" << f.height
      << "\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
  auto draw = [&](const std::vector<std::vector<PlotPoint>>& lines, const char* color, double w) {
    for (const auto& line : lines) {
      out << "<polyline fill=\"none\" stroke=\"" << color << "\" stroke-width=\"" << w << "\" points=\"";
      for (const PlotPoint& p : line) out << f.px(p.x_mm) << ',' << f.py(p.y_mm) << ' ';
      out << "\"/>\n";
    }
  };
  draw(plot.planned, "#0078c8", 3);
  draw(plot.executed, "#dc0000", 1);
  out << "<line x1=\"20\" y1=\"20\" x2=\"60\" y2=\"20\" stroke=\"#0078c8\" stroke-width=\"3\"/>"
         "<text x=\"70\" y=\"25\" font-family=\"sans-serif\" font-size=\"14\">planned (lattice targets)</text>\n"
         "<line x1=\"20\" y1=\"45\" x2=\"60\" y2=\"45\" stroke=\"#dc0000\" stroke-width=\"1\"/>"
         "<text x=\"70\" y=\"50\" font-family=\"sans-serif\" font-size=\"14\">executed (measured carriage)</text>\n"
         "</svg>\n";
  if (!out) throw std::runtime_error("cannot write plot " + path);
}

}  // namespace

void write_plot(const PathPlot& plot, const std::string& path) {
  const auto ends_with = [&](std::string_view suffix) {
    return path.size() >= suffix.size() && path.compare(path.size() - suffix.size(), suffix.size(), suffix) == 0;
  };
  if (ends_with(".png")) {
    write_png(plot, path);
  } else if (ends_with(".svg")) {
    write_svg(plot, path);
  } else {
    throw std::runtime_error("--plot wants a .png or .svg file: " + path);
  }
}

}  // namespace autoseal::sim
