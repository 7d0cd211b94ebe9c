#include "autoseal/sim/path_plot.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace autoseal::sim {

namespace {

// The drawing area below the legend; Y up.
struct Frame {
  double min_x, max_x, min_y, max_y, scale;
  int width = kPlotWidthPx, height = kPlotHeightPx;
  int left = 60, right = 40, top = 130, bottom = 50;
  double px(double x) const { return left + (x - min_x) * scale; }
  double py(double y) const { return height - bottom - (y - min_y) * scale; }
};

Frame fit(const PathPlot& plot) {
  Frame f{std::numeric_limits<double>::max(), std::numeric_limits<double>::lowest(),
          std::numeric_limits<double>::max(), std::numeric_limits<double>::lowest(), 1};
  const auto take = [&](double x, double y) {
    f.min_x = std::min(f.min_x, x);
    f.max_x = std::max(f.max_x, x);
    f.min_y = std::min(f.min_y, y);
    f.max_y = std::max(f.max_y, y);
  };
  for (const auto* set : {&plot.travel, &plot.planned, &plot.executed}) {
    for (const auto& line : *set) {
      for (const PlotPoint& p : line) take(p.x_mm, p.y_mm);
    }
  }
  if (plot.table) {
    take(plot.table->min_stop_x_mm, plot.table->min_stop_y_mm);
    take(plot.table->max_stop_x_mm, plot.table->max_stop_y_mm);
  }
  if (f.min_x > f.max_x) f.min_x = f.max_x = f.min_y = f.max_y = 0;
  const double span_x = std::max(f.max_x - f.min_x, 1.0);
  const double span_y = std::max(f.max_y - f.min_y, 1.0);
  f.scale = std::min((f.width - f.left - f.right) / span_x, (f.height - f.top - f.bottom) / span_y);
  return f;
}

std::string mm_text(double v) {
  std::ostringstream os;
  os << std::round(v * 10) / 10;
  return os.str();
}

// Colours (BGR for OpenCV; the SVG has the same as hex).
const cv::Scalar kTravelRect(90, 160, 40), kStops(150, 150, 150), kSwitch(0, 140, 255),
    kMoves(70, 70, 70), kPlanned(200, 120, 0), kExecuted(0, 0, 220);
std::string hex(const cv::Scalar& bgr) {
  char s[8];
  std::snprintf(s, sizeof s, "#%02x%02x%02x", static_cast<int>(bgr[2]), static_cast<int>(bgr[1]),
                static_cast<int>(bgr[0]));
  return s;
}

const char* kLegend[] = {"travel (soft limits 0 .. travel)", "hard stops", "limit switches (trip points)",
                         "travel moves, homing, jogs (dashed)", "bead path: planned (lattice targets)",
                         "bead path: executed (carriage)"};

void dashed(cv::Mat& image, const std::vector<cv::Point2d>& pts, const cv::Scalar& color, int w) {
  constexpr double kOn = 9, kOff = 6;
  double phase = 0;  // distance into the current on+off period
  for (size_t i = 1; i < pts.size(); ++i) {
    const cv::Point2d a = pts[i - 1], b = pts[i];
    const double len = std::hypot(b.x - a.x, b.y - a.y);
    double at = 0;
    while (at < len) {
      const double left_in_period = (phase < kOn ? kOn : kOn + kOff) - phase;
      const double step = std::min(left_in_period, len - at);
      if (phase < kOn) {
        const cv::Point2d p = a + (b - a) * (at / len), q = a + (b - a) * ((at + step) / len);
        cv::line(image, cv::Point(cvRound(p.x), cvRound(p.y)), cv::Point(cvRound(q.x), cvRound(q.y)),
                 color, w, cv::LINE_AA);
      }
      at += step;
      phase = std::fmod(phase + step, kOn + kOff);
    }
  }
}

// A switch marker: a triangle pointing into the travel from the switch's side.
std::vector<cv::Point> switch_triangle(const Frame& f, const PlotSwitch& s) {
  const double x = f.px(s.at.x_mm), y = f.py(s.at.y_mm);
  constexpr double a = 9;
  // Direction into the travel, in pixels.
  double dx = 0, dy = 0;
  if (s.x_axis) dx = s.min ? 1 : -1;
  else dy = s.min ? -1 : 1;  // Y up: into the travel from Y-min is up on screen
  const double nx = -dy, ny = dx;  // perpendicular
  return {cv::Point(cvRound(x + dx * a), cvRound(y + dy * a)),
          cv::Point(cvRound(x - dx * a + nx * a), cvRound(y - dy * a + ny * a)),
          cv::Point(cvRound(x - dx * a - nx * a), cvRound(y - dy * a - ny * a))};
}

void write_png(const PathPlot& plot, const std::string& path) {
  const Frame f = fit(plot);
  cv::Mat image(f.height, f.width, CV_8UC3, cv::Scalar(255, 255, 255));
  const auto pt = [&](double x, double y) { return cv::Point(cvRound(f.px(x)), cvRound(f.py(y))); };
  const auto text = [&](const std::string& s, cv::Point at, double size = 0.5,
                        const cv::Scalar& color = {0, 0, 0}) {
    cv::putText(image, s, at, cv::FONT_HERSHEY_SIMPLEX, size, color, 1, cv::LINE_AA);
  };
  if (plot.table) {
    const PlotTable& t = *plot.table;
    dashed(image,
           {cv::Point2d(f.px(t.min_stop_x_mm), f.py(t.min_stop_y_mm)),
            cv::Point2d(f.px(t.max_stop_x_mm), f.py(t.min_stop_y_mm)),
            cv::Point2d(f.px(t.max_stop_x_mm), f.py(t.max_stop_y_mm)),
            cv::Point2d(f.px(t.min_stop_x_mm), f.py(t.max_stop_y_mm)),
            cv::Point2d(f.px(t.min_stop_x_mm), f.py(t.min_stop_y_mm))},
           kStops, 1);
    cv::rectangle(image, pt(0, 0), pt(t.travel_x_mm, t.travel_y_mm), kTravelRect, 2, cv::LINE_AA);
    text("0,0", pt(0, 0) + cv::Point(4, -6), 0.45, kTravelRect);
    text(mm_text(t.travel_x_mm) + "," + mm_text(t.travel_y_mm) + " mm",
         pt(t.travel_x_mm, t.travel_y_mm) + cv::Point(-110, 18), 0.45, kTravelRect);
    for (const PlotSwitch& s : t.switches) {
      const std::vector<cv::Point> tri = switch_triangle(f, s);
      cv::fillConvexPoly(image, tri, kSwitch, cv::LINE_AA);
      const cv::Point at = pt(s.at.x_mm, s.at.y_mm);
      const cv::Point offset = s.x_axis ? cv::Point(s.min ? 12 : -62, 5) : cv::Point(12, s.min ? -8 : 16);
      text(s.name, at + offset, 0.45, kSwitch);
    }
  }
  const auto points_of = [&](const std::vector<PlotPoint>& line) {
    std::vector<cv::Point2d> pts;
    for (const PlotPoint& p : line) pts.emplace_back(f.px(p.x_mm), f.py(p.y_mm));
    return pts;
  };
  for (const auto& line : plot.travel) dashed(image, points_of(line), kMoves, 2);
  const auto solid = [&](const std::vector<std::vector<PlotPoint>>& lines, const cv::Scalar& c, int w) {
    for (const auto& line : lines) {
      std::vector<cv::Point> pts;
      for (const cv::Point2d& p : points_of(line)) pts.emplace_back(cvRound(p.x), cvRound(p.y));
      if (pts.size() >= 2) cv::polylines(image, pts, false, c, w, cv::LINE_AA);
    }
  };
  solid(plot.planned, kPlanned, 3);
  solid(plot.executed, kExecuted, 1);

  // The legend, in two columns above the drawing.
  for (int i = 0; i < 6; ++i) {
    const int x = 20 + (i / 3) * 480, y = 25 + (i % 3) * 30;
    const cv::Point a(x, y), b(x + 40, y);
    switch (i) {
      case 0: cv::line(image, a, b, kTravelRect, 2, cv::LINE_AA); break;
      case 1: dashed(image, {cv::Point2d(a), cv::Point2d(b)}, kStops, 1); break;
      case 2: {
        const PlotSwitch s{"", {0, 0}, true, true};
        Frame g = f;
        g.min_x = g.min_y = 0;
        g.scale = 1;
        g.left = x + 20;
        g.bottom = g.height - y;
        cv::fillConvexPoly(image, switch_triangle(g, s), kSwitch, cv::LINE_AA);
        break;
      }
      case 3: dashed(image, {cv::Point2d(a), cv::Point2d(b)}, kMoves, 1); break;
      case 4: cv::line(image, a, b, kPlanned, 3, cv::LINE_AA); break;
      case 5: cv::line(image, a, b, kExecuted, 1, cv::LINE_AA); break;
    }
    text(kLegend[i], {x + 50, y + 5}, 0.5);
  }
  text("machine mm, X right, Y up", {f.width - 250, f.height - 15}, 0.45, {90, 90, 90});
  if (!cv::imwrite(path, image)) throw std::runtime_error("cannot write plot " + path);
}

void write_svg(const PathPlot& plot, const std::string& path) {
  const Frame f = fit(plot);
  std::ofstream out(path);
  if (!out) throw std::runtime_error("cannot write plot " + path);
  out << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << f.width << "\" height=\"" << f.height
      << "\" font-family=\"sans-serif\" font-size=\"14\">\n"
         "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
  const auto polyline = [&](const std::vector<PlotPoint>& line, const cv::Scalar& color, double w,
                            bool dash) {
    out << "<polyline fill=\"none\" stroke=\"" << hex(color) << "\" stroke-width=\"" << w << "\""
        << (dash ? " stroke-dasharray=\"9 6\"" : "") << " points=\"";
    for (const PlotPoint& p : line) out << f.px(p.x_mm) << ',' << f.py(p.y_mm) << ' ';
    out << "\"/>\n";
  };
  if (plot.table) {
    const PlotTable& t = *plot.table;
    polyline({{t.min_stop_x_mm, t.min_stop_y_mm}, {t.max_stop_x_mm, t.min_stop_y_mm},
              {t.max_stop_x_mm, t.max_stop_y_mm}, {t.min_stop_x_mm, t.max_stop_y_mm},
              {t.min_stop_x_mm, t.min_stop_y_mm}},
             kStops, 1, true);
    polyline({{0, 0}, {t.travel_x_mm, 0}, {t.travel_x_mm, t.travel_y_mm}, {0, t.travel_y_mm}, {0, 0}},
             kTravelRect, 2, false);
    for (const PlotSwitch& s : t.switches) {
      out << "<polygon fill=\"" << hex(kSwitch) << "\" points=\"";
      for (const cv::Point& p : switch_triangle(f, s)) out << p.x << ',' << p.y << ' ';
      out << "\"/><text x=\"" << f.px(s.at.x_mm) + (s.x_axis ? (s.min ? 12 : -62) : 12) << "\" y=\""
          << f.py(s.at.y_mm) + (s.x_axis ? 5 : (s.min ? -8 : 16)) << "\" fill=\"" << hex(kSwitch)
          << "\">" << s.name << "</text>\n";
    }
  }
  for (const auto& line : plot.travel) polyline(line, kMoves, 1, true);
  for (const auto& line : plot.planned) polyline(line, kPlanned, 3, false);
  for (const auto& line : plot.executed) polyline(line, kExecuted, 1, false);
  const cv::Scalar colors[] = {kTravelRect, kStops, kSwitch, kMoves, kPlanned, kExecuted};
  for (int i = 0; i < 6; ++i) {
    const int x = 20 + (i / 3) * 480, y = 25 + (i % 3) * 30;
    out << "<line x1=\"" << x << "\" y1=\"" << y << "\" x2=\"" << x + 40 << "\" y2=\"" << y
        << "\" stroke=\"" << hex(colors[i]) << "\" stroke-width=\"" << (i == 4 ? 3 : i == 0 ? 2 : 1)
        << "\"" << (i == 1 || i == 3 ? " stroke-dasharray=\"9 6\"" : "") << "/><text x=\"" << x + 50
        << "\" y=\"" << y + 5 << "\">" << kLegend[i] << "</text>\n";
  }
  out << "</svg>\n";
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
