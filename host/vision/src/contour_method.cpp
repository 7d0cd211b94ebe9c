#include "autoseal/vision/contour_method.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include <opencv2/imgproc.hpp>

#include "autoseal/vision/vision_error.h"

namespace autoseal::vision {

namespace {

bool touches_border(const cv::Rect& r, cv::Size size, int margin) {
  return r.x <= margin || r.y <= margin || r.x + r.width >= size.width - margin ||
         r.y + r.height >= size.height - margin;
}

double signed_area(const std::vector<cv::Point>& contour) { return cv::contourArea(contour, true); }

// Bilinear sample with clamping at the image border.
double sample(const cv::Mat& grey, double x, double y) {
  x = std::clamp(x, 0.0, grey.cols - 1.0);
  y = std::clamp(y, 0.0, grey.rows - 1.0);
  const int x0 = std::min(static_cast<int>(x), grey.cols - 2 < 0 ? 0 : grey.cols - 2);
  const int y0 = std::min(static_cast<int>(y), grey.rows - 2 < 0 ? 0 : grey.rows - 2);
  const double fx = x - x0;
  const double fy = y - y0;
  const uchar* row0 = grey.ptr<uchar>(y0);
  const uchar* row1 = grey.ptr<uchar>(std::min(y0 + 1, grey.rows - 1));
  const int x1 = std::min(x0 + 1, grey.cols - 1);
  const double top = row0[x0] + fx * (row0[x1] - row0[x0]);
  const double bottom = row1[x0] + fx * (row1[x1] - row1[x0]);
  return top + fy * (bottom - top);
}

double distance_to_segment(cv::Point2d p, cv::Point2d a, cv::Point2d b) {
  const cv::Point2d d = b - a;
  const double length2 = d.dot(d);
  const double t = length2 > 0 ? std::clamp((p - a).dot(d) / length2, 0.0, 1.0) : 0.0;
  return std::hypot(p.x - a.x - d.x * t, p.y - a.y - d.y * t);
}

}  // namespace

cv::Mat close_edge_gaps(const cv::Mat& edges, int radius) {
  if (radius <= 0) {
    return edges.clone();
  }
  const cv::Mat disc = cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(2 * radius + 1, 2 * radius + 1));
  cv::Mat grown;
  cv::dilate(edges, grown, disc, cv::Point(-1, -1), 1, cv::BORDER_CONSTANT, 0);
  return grown;
}

PartOutline choose_part(const cv::Mat& closed_edges, const PartRules& rules) {
  CV_Assert(closed_edges.type() == CV_8UC1);
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(closed_edges, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
  const cv::Size size = closed_edges.size();
  const double min_area = rules.min_area_fraction * size.area();

  int best = -1;
  double best_area = 0.0;
  double second_area = 0.0;
  double largest_open_extent = 0.0;     // bounding-box area of the biggest open curve away from the edge
  double largest_border_extent = 0.0;   // bounding-box area of the biggest structure touching the edge
  for (size_t i = 0; i < contours.size(); ++i) {
    const auto& contour = contours[i];
    const cv::Rect bounds = cv::boundingRect(contour);
    const double extent = bounds.area();
    if (touches_border(bounds, size, rules.border_margin)) {
      largest_border_extent = std::max(largest_border_extent, extent);
      continue;
    }
    const double area = std::abs(signed_area(contour));
    const double perimeter = cv::arcLength(contour, true);
    if (area < rules.min_solidity * perimeter) {
      largest_open_extent = std::max(largest_open_extent, extent);
      continue;
    }
    if (area > best_area) {
      second_area = best_area;
      best_area = area;
      best = static_cast<int>(i);
    } else if (area > second_area) {
      second_area = area;
    }
  }

  PartOutline part;
  if (largest_border_extent >= std::max(min_area, 0.5 * best_area)) {
    throw VisionError(VisionErrorKind::kPartTouchesEdge,
                      "the part is cut by the frame edge (an outline runs into the image border); "
                      "move the part or the camera so the whole part is in the photo");
  }
  if (best < 0 || best_area < min_area) {
    if (largest_open_extent >= min_area) {
      part.closed = false;  // let the caller bridge wider gaps
      return part;
    }
    throw VisionError(VisionErrorKind::kNoPart,
                      "no part found: no closed outline covers at least " +
                          std::to_string(static_cast<int>(rules.min_area_fraction * 100)) +
                          " % of the photo (empty background, or too little contrast?)");
  }
  if (largest_open_extent > 1.5 * best_area) {
    part.closed = false;  // something bigger than the best region is still an open curve
    return part;
  }
  if (second_area >= rules.ambiguity_ratio * best_area) {
    std::ostringstream message;
    message << "ambiguous: two parts of similar size (" << static_cast<long>(best_area) << " and "
            << static_cast<long>(second_area) << " px^2); photograph one part at a time";
    throw VisionError(VisionErrorKind::kAmbiguousParts, message.str());
  }
  part.contour = std::move(contours[static_cast<size_t>(best)]);
  if (rules.grown_by > 0) {
    cv::Mat region = cv::Mat::zeros(size, CV_8UC1);
    cv::drawContours(region, std::vector<std::vector<cv::Point>>{part.contour}, 0, cv::Scalar(255), cv::FILLED);
    const int r = rules.grown_by;
    cv::erode(region, region, cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(2 * r + 1, 2 * r + 1)),
              cv::Point(-1, -1), 1, cv::BORDER_CONSTANT, 0);
    std::vector<std::vector<cv::Point>> shrunk;
    cv::findContours(region, shrunk, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
    if (!shrunk.empty()) {
      part.contour = std::move(*std::max_element(shrunk.begin(), shrunk.end(), [](const auto& a, const auto& b) {
        return cv::contourArea(a) < cv::contourArea(b);
      }));
    }
  }
  part.area = best_area;
  part.second_area = second_area;
  part.closed = true;
  return part;
}

std::vector<cv::Point2d> refine_outline(const cv::Mat& grey, const std::vector<cv::Point>& contour, int scale,
                                        double search_working_px) {
  CV_Assert(grey.type() == CV_8UC1 && scale >= 1);
  const size_t n = contour.size();
  std::vector<cv::Point2d> refined(n);
  if (n < 3) {
    for (size_t i = 0; i < n; ++i) refined[i] = cv::Point2d(contour[i]);
    return refined;
  }
  const double s = scale;
  auto to_full = [s](cv::Point p) { return cv::Point2d((p.x + 0.5) * s - 0.5, (p.y + 0.5) * s - 0.5); };
  // Outward normal: the contour runs counter-clockwise on screen when its signed area is positive.
  const double orientation = signed_area(contour) > 0 ? 1.0 : -1.0;

  // Profiles along the normal, on the unsmoothed full-resolution photo: bilinear samples every
  // h px across +/- (search + level window), averaged over a short tangential band (3 samples).
  const double unit = std::max(1.0, s / 2.0);  // full px; the level windows scale with the working px
  const double level_near = 2.0 * unit;        // the plateaus are read this far from the step ...
  const double level_far = 4.0 * unit;         // ... to this far
  const double h = 0.5;
  const double search = search_working_px * s + 1.0;
  const int half = static_cast<int>(std::ceil((search + level_far) / h)) + 2;
  const double band = 0.25 * s;
  const int k = std::max(2, static_cast<int>(std::lround(2.0 * std::sqrt(s))));  // tangent half-span

  // Polarity: is the part brighter than its surroundings? Decided once from the whole outline.
  double polarity_sum = 0.0;
  std::vector<cv::Point2d> normals(n);
  for (size_t i = 0; i < n; ++i) {
    const cv::Point a = contour[(i + n - static_cast<size_t>(k) % n) % n];
    const cv::Point b = contour[(i + static_cast<size_t>(k)) % n];
    cv::Point2d t(b.x - a.x, b.y - a.y);
    const double length = std::hypot(t.x, t.y);
    if (length < 1e-9) {
      normals[i] = cv::Point2d(0, 0);
      continue;
    }
    t /= length;
    // For a positive (counter-clockwise on screen, y down) contour the outside is on the right of t.
    normals[i] = cv::Point2d(t.y, -t.x) * orientation * -1.0;
    const cv::Point2d p = to_full(contour[i]);
    polarity_sum += sample(grey, p.x - normals[i].x * 2 * s, p.y - normals[i].y * 2 * s) -
                    sample(grey, p.x + normals[i].x * 2 * s, p.y + normals[i].y * 2 * s);
  }
  const double polarity = polarity_sum >= 0 ? 1.0 : -1.0;  // +1: inside brighter

  std::vector<double> mids(n, 0.0);
  std::vector<char> found(n, 0);
  std::vector<double> profile(static_cast<size_t>(2 * half + 1));
  std::vector<double> plateau;
  const int span = std::max(1, static_cast<int>(std::lround(0.5 / h)));  // derivative over +/- 0.5 px
  const int near_j = static_cast<int>(std::lround(level_near / h));
  const int far_j = static_cast<int>(std::lround(level_far / h));
  for (size_t i = 0; i < n; ++i) {
    const cv::Point2d normal = normals[i];
    if (normal.x == 0.0 && normal.y == 0.0) {
      continue;
    }
    const cv::Point2d tangent(-normal.y, normal.x);
    const cv::Point2d p = to_full(contour[i]);
    for (int j = -half; j <= half; ++j) {
      const cv::Point2d q = p + normal * (j * h);
      profile[static_cast<size_t>(j + half)] =
          (sample(grey, q.x - tangent.x * band, q.y - tangent.y * band) + sample(grey, q.x, q.y) +
           sample(grey, q.x + tangent.x * band, q.y + tangent.y * band)) / 3.0;
    }
    auto at = [&](int j) { return polarity * profile[static_cast<size_t>(j + half)]; };  // part positive
    // 1. The step: the strongest rise towards the part within +/- search.
    const int reach = static_cast<int>(std::floor(search / h));
    double best = 0.0;
    int best_j = 0;
    for (int j = -reach; j <= reach; ++j) {
      const double step = at(j - span) - at(j + span);
      if (step > best) {
        best = step;
        best_j = j;
      }
    }
    if (best <= 4.0) {
      continue;  // no clear step
    }
    // 2. The local part and background levels: medians of the plateaus either side of the step
    //    (a lighting gradient or dim light changes both, the midway level follows them).
    auto median_of = [&](int from, int to) {
      plateau.clear();
      for (int j = from; j <= to; ++j) plateau.push_back(at(j));
      std::nth_element(plateau.begin(), plateau.begin() + static_cast<std::ptrdiff_t>(plateau.size() / 2), plateau.end());
      return plateau[plateau.size() / 2];
    };
    const double part_level = median_of(best_j - far_j, best_j - near_j);
    const double background_level = median_of(best_j + near_j, best_j + far_j);
    if (part_level - background_level <= 4.0) {
      continue;
    }
    mids[i] = polarity * 0.5 * (part_level + background_level);  // grey levels again
    found[i] = 1;
  }
  // Points without a clear step take the level of the nearest one that has one.
  size_t first_found = n;
  for (size_t i = 0; i < n && first_found == n; ++i) {
    if (found[i]) first_found = i;
  }
  if (first_found == n) {
    for (size_t i = 0; i < n; ++i) refined[i] = to_full(contour[i]);
    return refined;
  }
  for (size_t d = 1; d <= n; ++d) {
    const size_t i = (first_found + d) % n;
    if (!found[i]) mids[i] = mids[(i + n - 1) % n];
  }

  // The iso-contour of the midway level, found on the full-resolution pixels in a band around the
  // coarse outline: inside the band a pixel is "part" when it is brighter (for the part's polarity)
  // than the local midway level, outside the band the coarse region decides. The outer boundary of
  // that binary image (findContours) is the pixel chain along the iso-contour; each chain pixel is
  // moved to the linear-interpolated crossing of the level towards its outside 4-neighbours.
  // The band and its levels live on the working grid (working pixel (u, v) covers full pixels
  // [u s, u s + s) x [v s, v s + s)); only the band's full pixels are thresholded.
  const int band_working = static_cast<int>(std::ceil(search_working_px + 1.0 / s)) + 1;
  cv::Rect box = cv::boundingRect(contour);  // working px
  box.x -= band_working + 1;
  box.y -= band_working + 1;
  box.width += 2 * band_working + 2;
  box.height += 2 * band_working + 2;
  box &= cv::Rect(0, 0, grey.cols / scale, grey.rows / scale);
  std::vector<cv::Point> local(n);
  for (size_t i = 0; i < n; ++i) local[i] = contour[i] - box.tl();
  cv::Mat band_mask = cv::Mat::zeros(box.size(), CV_8UC1);
  for (size_t i = 0; i < n; ++i) {
    cv::line(band_mask, local[i], local[(i + 1) % n], cv::Scalar(1), 2 * band_working + 1, cv::LINE_8);
  }
  const cv::Rect full_box(box.x * scale, box.y * scale, box.width * scale, box.height * scale);
  const cv::Mat roi = grey(full_box);
  // Outside the band the coarse region decides (filled at full resolution) ...
  std::vector<cv::Point> full_contour(n);
  for (size_t i = 0; i < n; ++i) {
    const cv::Point2d p = to_full(contour[i]) - cv::Point2d(full_box.tl());
    full_contour[i] = cv::Point(static_cast<int>(std::lround(p.x)), static_cast<int>(std::lround(p.y)));
  }
  cv::Mat binary = cv::Mat::zeros(full_box.size(), CV_8UC1);
  cv::fillPoly(binary, std::vector<std::vector<cv::Point>>{full_contour}, cv::Scalar(1), cv::LINE_8);
  // ... the part's brightness polarity from the band's inner and outer halves (the normals above may
  // point either way; the level does not care) ...
  double inner_sum = 0.0;
  double outer_sum = 0.0;
  long inner_count = 0;
  long outer_count = 0;
  for (int v = 0; v < box.height; ++v) {
    const uchar* in_band = band_mask.ptr<uchar>(v);
    for (int u = 0; u < box.width; ++u) {
      if (!in_band[u]) continue;
      const int x = u * scale + scale / 2;
      const int y = v * scale + scale / 2;
      if (binary.at<uchar>(y, x)) {
        inner_sum += roi.at<uchar>(y, x);
        ++inner_count;
      } else {
        outer_sum += roi.at<uchar>(y, x);
        ++outer_count;
      }
    }
  }
  const double bright = inner_count == 0 || outer_count == 0 ||
                                inner_sum / static_cast<double>(inner_count) >= outer_sum / static_cast<double>(outer_count)
                            ? 1.0
                            : -1.0;
  // ... and inside the band a pixel is part when it is beyond the strictest of the midway levels of
  // the outline points near it: where the background changes along the edge (the mat, then a lit
  // side wall beside a part's top face), a point's level must not make the lighter background part.
  cv::Mat level(box.size(), CV_32F, cv::Scalar(bright > 0 ? 0.0 : 255.0));
  for (size_t i = 0; i < n; ++i) cv::line(level, local[i], local[(i + 1) % n], cv::Scalar(mids[i]), 1, cv::LINE_8);
  const cv::Mat near = cv::getStructuringElement(cv::MORPH_RECT, cv::Size(2 * band_working + 1, 2 * band_working + 1));
  if (bright > 0) {
    cv::dilate(level, level, near);
  } else {
    cv::erode(level, level, near);
  }
  for (int v = 0; v < box.height; ++v) {
    const uchar* in_band = band_mask.ptr<uchar>(v);
    const float* mid_row = level.ptr<float>(v);
    for (int u = 0; u < box.width; ++u) {
      if (!in_band[u]) continue;
      const double mid = static_cast<double>(mid_row[u]);
      for (int y = v * scale; y < v * scale + scale; ++y) {
        const uchar* g = roi.ptr<uchar>(y);
        uchar* out = binary.ptr<uchar>(y);
        for (int x = u * scale; x < u * scale + scale; ++x) out[x] = static_cast<uchar>(bright * (g[x] - mid) > 0.0);
      }
    }
  }
  std::vector<std::vector<cv::Point>> chains;
  cv::findContours(binary, chains, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
  if (chains.empty()) {
    for (size_t i = 0; i < n; ++i) refined[i] = to_full(contour[i]);
    return refined;
  }
  const std::vector<cv::Point>& chain = *std::max_element(chains.begin(), chains.end(), [](const auto& l, const auto& r) {
    return cv::contourArea(l) < cv::contourArea(r);
  });
  auto value = [&](cv::Point q, double mid) { return bright * (roi.at<uchar>(q) - mid); };
  const cv::Point steps[4] = {{1, 0}, {-1, 0}, {0, 1}, {0, -1}};
  std::vector<cv::Point2d> iso;
  iso.reserve(chain.size());
  for (const cv::Point& p : chain) {
    const double mid = static_cast<double>(level.at<float>(p.y / scale, p.x / scale));
    const double vp = value(p, mid);
    cv::Point2d sum(0, 0);
    int count = 0;
    for (const cv::Point& d : steps) {
      const cv::Point q = p + d;
      if (q.x < 0 || q.y < 0 || q.x >= full_box.width || q.y >= full_box.height || binary.at<uchar>(q)) continue;
      const double vq = value(q, mid);
      const double t = vp - vq > 1e-9 ? std::clamp(vp / (vp - vq), 0.0, 1.0) : 0.5;
      sum += cv::Point2d(p) + cv::Point2d(d) * t;
      ++count;
    }
    iso.push_back(count > 0 ? sum / count : cv::Point2d(p));
  }
  // One point per working pixel along the outline (the chain has one per full-resolution pixel).
  std::vector<cv::Point2d> out;
  out.reserve(iso.size() / static_cast<size_t>(scale) + 1);
  for (size_t i = 0; i < iso.size(); i += static_cast<size_t>(scale)) {
    out.push_back(iso[i] + cv::Point2d(full_box.tl()));
  }
  return out;
}

double edge_blur_px(const cv::Mat& grey, const std::vector<cv::Point2d>& outline) {
  CV_Assert(grey.type() == CV_8UC1);
  const int n = static_cast<int>(outline.size());
  constexpr int kSpan = 3;         // neighbours each side for the normal
  constexpr double kH = 0.25;      // profile sample spacing, px
  constexpr int kHalf = 20;        // +/- 5 px
  std::vector<double> widths;
  std::vector<double> profile(2 * kHalf + 1);
  const int stride = std::max(1, n / 200);
  for (int i = 0; i < n; i += stride) {
    const cv::Point2d a = outline[static_cast<size_t>((i - kSpan + n) % n)];
    const cv::Point2d b = outline[static_cast<size_t>((i + kSpan) % n)];
    const cv::Point2d c = outline[static_cast<size_t>(i)];
    cv::Point2d t = b - a;
    const double length = std::hypot(t.x, t.y);
    if (length < 1e-9) continue;
    t /= length;
    // Straight stretches only: the point lies on the chord of its neighbours.
    const cv::Point2d off = c - a;
    if (std::abs(off.x * t.y - off.y * t.x) > 0.15) continue;
    const cv::Point2d normal(t.y, -t.x);
    for (int j = -kHalf; j <= kHalf; ++j) profile[static_cast<size_t>(j + kHalf)] = sample(grey, c.x + normal.x * j * kH, c.y + normal.y * j * kH);
    const double lo_end = 0.5 * (profile[0] + profile[1]);
    const double hi_end = 0.5 * (profile[profile.size() - 1] + profile[profile.size() - 2]);
    const double contrast = hi_end - lo_end;
    if (std::abs(contrast) < 20.0) continue;
    // The rise from 25 % to 75 % of the step (1.35 sigma for a Gaussian edge), first crossings
    // outward from the middle.
    auto crossing = [&](double fraction) {
      const double level = lo_end + fraction * contrast;
      for (int j = 0; j < 2 * kHalf; ++j) {
        const double u = profile[static_cast<size_t>(j)] - level;
        const double v = profile[static_cast<size_t>(j + 1)] - level;
        if ((u <= 0) != (v <= 0)) return (j + u / (u - v)) * kH;
      }
      return -1.0;
    };
    const double q1 = crossing(0.25);
    const double q3 = crossing(0.75);
    if (q1 < 0 || q3 < 0) continue;
    widths.push_back(std::abs(q3 - q1) / 1.349);
  }
  if (widths.size() < 8) return 0.0;
  std::nth_element(widths.begin(), widths.begin() + static_cast<std::ptrdiff_t>(widths.size() / 2), widths.end());
  return widths[widths.size() / 2];
}

void restore_corners(std::vector<cv::Point2d>& outline, double spacing_px, double max_blur_cut_px) {
  const int n = static_cast<int>(outline.size());
  constexpr int kTurnSpan = 3;      // points on each side used to measure the turn
  constexpr int kFitLength = 6;     // points per side fitted with a line
  constexpr int kMaxRegion = 12;    // a longer turning stretch is a curve, not a corner
  constexpr double kTurnDegrees = 35.0;
  const double kStraightCos = std::cos(8.0 * CV_PI / 180.0);  // a side's two windows agree within 8 deg
  if (n < 4 * (kFitLength + kTurnSpan)) {
    return;
  }
  auto at = [&](int i) { return outline[static_cast<size_t>(((i % n) + n) % n)]; };
  std::vector<char> turning(static_cast<size_t>(n), 0);
  const double cos_limit = std::cos(kTurnDegrees * CV_PI / 180.0);
  for (int i = 0; i < n; ++i) {
    const cv::Point2d d1 = at(i) - at(i - kTurnSpan);
    const cv::Point2d d2 = at(i + kTurnSpan) - at(i);
    const double norms = std::hypot(d1.x, d1.y) * std::hypot(d2.x, d2.y);
    turning[static_cast<size_t>(i)] = norms > 0 && d1.dot(d2) / norms < cos_limit;
  }
  // Noise splits one rounded corner into several short turns: join turns at most two points apart.
  {
    const std::vector<char> raw = turning;
    for (int i = 0; i < n; ++i) {
      if (raw[static_cast<size_t>(i)]) continue;
      const bool before = raw[static_cast<size_t>((i + n - 1) % n)] || raw[static_cast<size_t>((i + n - 2) % n)];
      const bool after = raw[static_cast<size_t>((i + 1) % n)] || raw[static_cast<size_t>((i + 2) % n)];
      if (before && after) turning[static_cast<size_t>(i)] = 1;
    }
  }
  int origin = -1;
  for (int i = 0; i < n; ++i) {
    if (!turning[static_cast<size_t>(i)]) {
      origin = i;
      break;
    }
  }
  if (origin < 0) {
    return;
  }
  struct Region {
    int first;
    int last;  // inclusive, may exceed n (wraps)
  };
  std::vector<Region> regions;
  for (int j = 1; j <= n; ++j) {
    const int i = origin + j;
    if (turning[static_cast<size_t>(i % n)] && !turning[static_cast<size_t>((i - 1) % n)]) {
      int last = i;
      while (turning[static_cast<size_t>((last + 1) % n)]) ++last;
      regions.push_back({i, last});
    }
  }
  auto fit = [&](int from, int to, cv::Vec4f& line) {
    std::vector<cv::Point2f> points;
    for (int i = from; i <= to; ++i) points.emplace_back(static_cast<float>(at(i).x), static_cast<float>(at(i).y));
    cv::fitLine(points, line, cv::DIST_L2, 0, 0.01, 0.01);
  };
  std::vector<char> remove(static_cast<size_t>(n), 0);
  std::vector<std::pair<int, cv::Point2d>> corners;  // replace the point at index with the corner
  for (size_t r = 0; r < regions.size(); ++r) {
    const Region region = regions[r];
    if (region.last - region.first + 1 > kMaxRegion) continue;
    const int left_to = region.first - 1;
    const int left_from = left_to - kFitLength + 1;
    const int right_from = region.last + 1;
    const int right_to = right_from + kFitLength - 1;
    bool clear = true;  // the fit windows must be free of other turns
    for (int i = left_from; i <= left_to && clear; ++i) clear = !turning[static_cast<size_t>(((i % n) + n) % n)];
    for (int i = right_from; i <= right_to && clear; ++i) clear = !turning[static_cast<size_t>(((i % n) + n) % n)];
    if (!clear) continue;
    cv::Vec4f a;
    cv::Vec4f b;
    fit(left_from, left_to, a);
    fit(right_from, right_to, b);
    const cv::Point2d da(a[0], a[1]);
    const cv::Point2d db(b[0], b[1]);
    // Both sides must be lines: where the next points out (if free of turns) run in another direction,
    // that side is an arc (a bolt ear meeting the plate through a fillet), and the "corner" of its
    // chord and the other side's line is no corner of the part.
    auto curves_away = [&](int from, int to, cv::Point2d direction) {
      for (int i = from; i <= to; ++i) {
        if (turning[static_cast<size_t>(((i % n) + n) % n)]) return false;
      }
      cv::Vec4f outer;
      fit(from, to, outer);
      return std::abs(direction.dot(cv::Point2d(outer[0], outer[1]))) < kStraightCos;
    };
    if (curves_away(left_from - kFitLength, left_from - 1, da) || curves_away(right_to + 1, right_to + kFitLength, db)) continue;
    const double cross = da.x * db.y - da.y * db.x;
    const double angle = std::abs(std::asin(std::clamp(cross, -1.0, 1.0))) * 180.0 / CV_PI;
    const double dot = da.dot(db);
    const double between = dot >= 0 ? angle : 180.0 - angle;  // angle between the two directions
    if (between < 25.0 || between > 155.0) continue;
    const cv::Point2d pa(a[2], a[3]);
    const cv::Point2d pb(b[2], b[3]);
    const double t = ((pb - pa).x * db.y - (pb - pa).y * db.x) / cross;
    const cv::Point2d corner = pa + da * t;
    const cv::Point2d middle = at((region.first + region.last) / 2);
    if (std::hypot(corner.x - middle.x, corner.y - middle.y) > 3.5 * spacing_px) continue;
    // How far the outline passes from the corner: the optical blur cuts a sharp corner by about
    // 0.8 sigma (half a pixel for a focused lens), a cast fillet or a rounded corner of radius r by
    // r (1 / sin(between / 2) - 1) (2.1 mm for a 5 mm corner at 90 degrees). Only the blur's cut is
    // undone: a round the photo resolves is the part's own shape.
    // The outline has a point per working px (`spacing_px` full px): the limit is in working px, so a
    // corner counts as sharp below the same radius in mm at every photo size (the working px is about
    // half a lattice step: rounds under ~3 mm at 320x240, ~1.7 mm from 640 px across up).
    const double cut_limit = max_blur_cut_px * std::max(1.0, spacing_px);
    double gap = std::numeric_limits<double>::infinity();
    for (int i = region.first - 1; i <= region.last; ++i) gap = std::min(gap, distance_to_segment(corner, at(i), at(i + 1)));
    if (gap > cut_limit) continue;
    for (int i = region.first; i <= region.last; ++i) remove[static_cast<size_t>(i % n)] = 1;
    corners.emplace_back(((region.first + region.last) / 2) % n, corner);
  }
  if (corners.empty()) {
    return;
  }
  std::vector<cv::Point2d> out;
  out.reserve(outline.size());
  std::vector<char> is_corner(static_cast<size_t>(n), 0);
  std::vector<cv::Point2d> corner_at(static_cast<size_t>(n));
  for (const auto& [index, corner] : corners) {
    is_corner[static_cast<size_t>(index)] = 1;
    corner_at[static_cast<size_t>(index)] = corner;
  }
  for (int i = 0; i < n; ++i) {
    if (is_corner[static_cast<size_t>(i)]) {
      out.push_back(corner_at[static_cast<size_t>(i)]);
    } else if (!remove[static_cast<size_t>(i)]) {
      out.push_back(outline[static_cast<size_t>(i)]);
    }
  }
  outline = std::move(out);
}

}  // namespace autoseal::vision
