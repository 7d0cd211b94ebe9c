// The bead's plot (bead_plot.h), drawn with OpenCV.
#include "autoseal/bead/bead_plot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>
#include <string>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace autoseal::bead {

namespace {

constexpr int kWidth = 1400, kHeight = 1000;
constexpr int kLeft = 80, kRight = 170, kTop = 110, kBottom = 60;
constexpr double kScaleMax = 2.0;  // the colour scale: 0 .. 2 times nominal

// Volume over nominal as a colour: dark blue (nothing) through green (nominal) to red (twice).
cv::Scalar colour_of(double ratio) {
  const double t = std::clamp(ratio / kScaleMax, 0.0, 1.0);
  cv::Mat1b v(1, 1, static_cast<uint8_t>(std::lround(t * 255)));
  cv::Mat3b c;
  cv::applyColorMap(v, c, cv::COLORMAP_JET);
  const cv::Vec3b b = c(0, 0);
  return {static_cast<double>(b[0]), static_cast<double>(b[1]), static_cast<double>(b[2])};
}

// A round tick spacing of about a tenth of `span`.
double tick_step(double span) {
  const double raw = span / 8;
  const double p = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 5.0, 10.0}) {
    if (m * p >= raw) return m * p;
  }
  return 10 * p;
}

std::string fixed(double v, int decimals) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

}  // namespace

void write_bead_plot(const BeadProfile& bead, const BeadFigures& f, const std::string& path) {
  const auto& bins = bead.bins();
  if (bins.empty()) throw std::runtime_error(path + ": no bead was laid to plot");
  double min_x = std::numeric_limits<double>::max(), max_x = std::numeric_limits<double>::lowest();
  double min_y = min_x, max_y = max_x;
  for (const BeadBin& b : bins) {
    min_x = std::min(min_x, b.at.x_mm);
    max_x = std::max(max_x, b.at.x_mm);
    min_y = std::min(min_y, b.at.y_mm);
    max_y = std::max(max_y, b.at.y_mm);
  }
  const double span = std::max({max_x - min_x, max_y - min_y, 1.0});
  min_x -= span * 0.04;
  max_x += span * 0.04;
  min_y -= span * 0.04;
  max_y += span * 0.04;
  const double scale = std::min((kWidth - kLeft - kRight) / (max_x - min_x),
                                (kHeight - kTop - kBottom) / (max_y - min_y));
  // The drawing centred in the room left of the scale bar.
  const double left = kLeft + ((kWidth - kLeft - kRight) - (max_x - min_x) * scale) / 2;
  const auto px = [&](const BeadPoint& p) {
    return cv::Point(static_cast<int>(std::lround(left + (p.x_mm - min_x) * scale)),
                     static_cast<int>(std::lround(kHeight - kBottom - (p.y_mm - min_y) * scale)));
  };
  cv::Mat3b img(kHeight, kWidth, cv::Vec3b(255, 255, 255));
  const cv::Scalar ink(40, 40, 40), grid(225, 225, 225);
  const int font = cv::FONT_HERSHEY_SIMPLEX;

  // Axes in mm, with a light grid.
  const int x0 = static_cast<int>(left), x1 = static_cast<int>(left + (max_x - min_x) * scale);
  const int y1 = kHeight - kBottom, y0 = static_cast<int>(kHeight - kBottom - (max_y - min_y) * scale);
  const double step = tick_step(span);
  for (double x = std::ceil(min_x / step) * step; x <= max_x; x += step) {
    const int u = px({x, min_y}).x;
    cv::line(img, {u, y0}, {u, y1}, grid, 1);
    cv::putText(img, fixed(x, step < 1 ? 1 : 0), {u - 14, y1 + 22}, font, 0.45, ink, 1, cv::LINE_AA);
  }
  for (double y = std::ceil(min_y / step) * step; y <= max_y; y += step) {
    const int v = px({min_x, y}).y;
    cv::line(img, {x0, v}, {x1, v}, grid, 1);
    cv::putText(img, fixed(y, step < 1 ? 1 : 0), {x0 - 50, v + 5}, font, 0.45, ink, 1, cv::LINE_AA);
  }
  cv::rectangle(img, {x0, y0}, {x1, y1}, ink, 1);
  cv::putText(img, "X (mm)", {(x0 + x1) / 2 - 25, kHeight - 15}, font, 0.5, ink, 1, cv::LINE_AA);
  cv::putText(img, "Y (mm)", {8, y0 - 12}, font, 0.5, ink, 1, cv::LINE_AA);

  // The bead: each bin from its point to the next, in its colour.
  const std::vector<double> ratio = bead.ratios(f.nominal_mm3_per_mm);
  for (size_t i = 0; i + 1 < bins.size(); ++i) {
    cv::line(img, px(bins[i].at), px(bins[i + 1].at), colour_of(ratio[i]), 5, cv::LINE_AA);
  }
  if (bins.size() == 1) cv::circle(img, px(bins[0].at), 4, colour_of(ratio[0]), cv::FILLED, cv::LINE_AA);
  // Gaps and blobs, ringed; the start (and the closure where the end meets it).
  for (size_t i = 0; i < bins.size(); ++i) {
    if (ratio[i] < BeadProfile::kGapRatio) cv::circle(img, px(bins[i].at), 9, {200, 60, 0}, 2, cv::LINE_AA);
    if (ratio[i] > BeadProfile::kBlobRatio) cv::circle(img, px(bins[i].at), 11, {0, 0, 200}, 2, cv::LINE_AA);
  }
  const cv::Point start = px(bins.front().at);
  cv::drawMarker(img, start, {0, 140, 0}, cv::MARKER_TRIANGLE_UP, 22, 3, cv::LINE_AA);
  cv::putText(img, f.closed ? "start / closure" : "start", start + cv::Point(14, -10), font, 0.55,
              {0, 120, 0}, 2, cv::LINE_AA);
  if (!f.closed) {
    const cv::Point end = px(bins.back().at);
    cv::drawMarker(img, end, {0, 0, 0}, cv::MARKER_SQUARE, 16, 2, cv::LINE_AA);
    cv::putText(img, "end", end + cv::Point(12, -8), font, 0.55, ink, 1, cv::LINE_AA);
  }

  // The scale bar: 0 .. 2 times nominal, the gap and blob thresholds marked.
  const int bx = kWidth - kRight + 40, bw = 26, by0 = kTop + 10, by1 = kHeight - kBottom - 10;
  for (int v = by0; v <= by1; ++v) {
    const double r = kScaleMax * (by1 - v) / static_cast<double>(by1 - by0);
    cv::line(img, {bx, v}, {bx + bw, v}, colour_of(r), 1);
  }
  cv::rectangle(img, {bx, by0}, {bx + bw, by1}, ink, 1);
  for (double r : {0.0, 0.5, 1.0, 1.5, 2.0}) {
    const int v = static_cast<int>(std::lround(by1 - r / kScaleMax * (by1 - by0)));
    cv::line(img, {bx + bw, v}, {bx + bw + 6, v}, ink, 1);
    cv::putText(img, fixed(r, 1) + "x", {bx + bw + 10, v + 5}, font, 0.5, ink, 1, cv::LINE_AA);
  }
  cv::putText(img, "volume/mm", {bx - 20, by0 - 28}, font, 0.5, ink, 1, cv::LINE_AA);
  cv::putText(img, "over nominal", {bx - 28, by0 - 10}, font, 0.5, ink, 1, cv::LINE_AA);

  // The title: the figures.
  char line1[256], line2[256];
  std::snprintf(line1, sizeof line1,
                "bead: %.1f mm of path, nominal %.3f mm^3/mm; CV %.1f %%, min %.2fx, max %.2fx nominal",
                f.length_mm, f.nominal_mm3_per_mm, 100 * f.cv, f.min_ratio, f.max_ratio);
  if (f.closed) {
    std::snprintf(line2, sizeof line2,
                  "%zu blob bins (>1.5x, red rings), %zu gap bins (<0.5x, blue rings); closure: gap %.1f mm, "
                  "excess %.1f mm, max %.2fx",
                  f.blobs, f.gaps, f.closure_gap_mm, f.closure_excess_mm, f.closure_max_ratio);
  } else {
    std::snprintf(line2, sizeof line2, "%zu blob bins (>1.5x, red rings), %zu gap bins (<0.5x, blue rings); open path",
                  f.blobs, f.gaps);
  }
  cv::putText(img, line1, {kLeft, 40}, font, 0.65, ink, 2, cv::LINE_AA);
  cv::putText(img, line2, {kLeft, 75}, font, 0.6, ink, 1, cv::LINE_AA);

  bool written = false;
  try {
    written = cv::imwrite(path, img);
  } catch (const cv::Exception&) {
    written = false;
  }
  if (!written) throw std::runtime_error(path + ": cannot write the bead plot (a .png path in a writable folder?)");
}

}  // namespace autoseal::bead
