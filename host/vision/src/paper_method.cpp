#include "autoseal/vision/paper_method.h"

#include <algorithm>
#include <cstdlib>

namespace autoseal::vision {

namespace {

int sign(int value) { return (value > 0) - (value < 0); }

bool is_edge(const cv::Mat& edges, int x, int y) { return edges.at<uchar>(y, x) != 0; }

}  // namespace

ProjectionBox localise_by_projection(const cv::Mat& edges, double xi_fraction) {
  CV_Assert(edges.type() == CV_8UC1);
  cv::Mat binary;
  cv::compare(edges, 0, binary, cv::CMP_GT);  // 255 / 0
  cv::Mat ipf_v;
  cv::Mat ipf_h;
  cv::reduce(binary, ipf_v, 0, cv::REDUCE_SUM, CV_32S);  // 1 x cols
  cv::reduce(binary, ipf_h, 1, cv::REDUCE_SUM, CV_32S);  // rows x 1
  ipf_v /= 255;
  ipf_h /= 255;
  auto bounds = [xi_fraction](const int* values, int n, int& first, int& last) {
    const int peak = *std::max_element(values, values + n);
    const double xi = std::max(2.0, xi_fraction * peak);
    first = 0;
    last = -1;
    for (int i = 0; i < n; ++i) {
      if (values[i] >= xi) {
        first = i;
        break;
      }
    }
    for (int i = n - 1; i >= 0; --i) {
      if (values[i] >= xi) {
        last = i;
        break;
      }
    }
    // The rapid change marks the part; its outermost rows and columns (the tip of a bolt ear, a
    // rounded corner) hold only a few edge pixels, below xi. The boundary is where the projection,
    // contiguous from the part, falls to zero: an isolated stray pixel is still left out.
    if (last >= first) {
      while (first > 0 && values[first - 1] > 0) --first;
      while (last + 1 < n && values[last + 1] > 0) ++last;
    }
  };
  ProjectionBox box;
  bounds(ipf_v.ptr<int>(0), ipf_v.cols, box.x1, box.x2);
  std::vector<int> rows(static_cast<size_t>(ipf_h.rows));
  for (int y = 0; y < ipf_h.rows; ++y) {
    rows[static_cast<size_t>(y)] = ipf_h.at<int>(y, 0);
  }
  bounds(rows.data(), ipf_h.rows, box.y1, box.y2);
  return box;
}

std::vector<cv::Point> quadrant_scan(const cv::Mat& edges, const ProjectionBox& box) {
  CV_Assert(edges.type() == CV_8UC1);
  std::vector<cv::Point> list;
  if (box.empty()) {
    return list;
  }
  // Centre of the box; "upper half" is y <= cy_upper, "lower half" y >= cy_upper + 1.
  const int cx2 = box.x1 + box.x2;  // 2 * cx, to keep the split exact for odd and even widths
  const int cy_upper = (box.y1 + box.y2) / 2;
  std::vector<int> upper_end(static_cast<size_t>(edges.cols), -1);  // lowest y taken by the upper run
  for (int x = box.x1; x <= box.x2; ++x) {
    int top = -1;
    for (int y = box.y1; y <= cy_upper; ++y) {
      if (is_edge(edges, x, y)) {
        top = y;
        break;
      }
    }
    if (top < 0) {
      continue;
    }
    int bottom = top;
    while (bottom + 1 <= cy_upper && is_edge(edges, x, bottom + 1)) {
      ++bottom;
    }
    upper_end[static_cast<size_t>(x)] = bottom;
    if (2 * x < cx2) {  // quadrant II: bottom to top
      for (int y = bottom; y >= top; --y) list.emplace_back(x, y);
    } else {  // quadrant I: top to bottom
      for (int y = top; y <= bottom; ++y) list.emplace_back(x, y);
    }
  }
  for (int x = box.x2; x >= box.x1; --x) {
    int bottom = -1;
    for (int y = box.y2; y > cy_upper; --y) {
      if (is_edge(edges, x, y)) {
        bottom = y;
        break;
      }
    }
    if (bottom < 0) {
      continue;
    }
    int top = bottom;
    while (top - 1 > cy_upper && top - 1 > upper_end[static_cast<size_t>(x)] && is_edge(edges, x, top - 1)) {
      --top;
    }
    if (2 * x >= cx2) {  // quadrant IV: top to bottom
      for (int y = top; y <= bottom; ++y) list.emplace_back(x, y);
    } else {  // quadrant III: bottom to top
      for (int y = bottom; y >= top; --y) list.emplace_back(x, y);
    }
  }
  return list;
}

std::vector<cv::Point> connect_pixels(const std::vector<cv::Point>& pixels) {
  std::vector<cv::Point> ring;
  if (pixels.empty()) {
    return ring;
  }
  ring.reserve(pixels.size() + pixels.size() / 4);
  auto append = [&ring](cv::Point p) {
    if (ring.empty() || ring.back() != p) ring.push_back(p);
  };
  append(pixels.front());
  for (size_t i = 1; i <= pixels.size(); ++i) {
    const cv::Point target = i < pixels.size() ? pixels[i] : pixels.front();
    cv::Point at = ring.back();
    while (std::abs(target.x - at.x) > 1 || std::abs(target.y - at.y) > 1) {
      at = cv::Point(at.x + sign(target.x - at.x), at.y + sign(target.y - at.y));
      append(at);
    }
    append(target);
  }
  if (ring.size() > 1 && ring.back() == ring.front()) {
    ring.pop_back();
  }
  return ring;
}

}  // namespace autoseal::vision
