#include "autoseal/vision/lattice.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <stdexcept>
#include <utility>

namespace autoseal::vision {

namespace {

int round_half_up(double value) { return static_cast<int>(std::floor(value + 0.5)); }

void dedupe_cyclic(std::vector<LatticePoint>& ring) {
  std::vector<LatticePoint> out;
  out.reserve(ring.size());
  for (const LatticePoint& p : ring) {
    if (out.empty() || out.back() != p) out.push_back(p);
  }
  while (out.size() > 1 && out.back() == out.front()) out.pop_back();
  ring = std::move(out);
}

bool adjacent(LatticePoint a, LatticePoint b) {
  return std::abs(a.x - b.x) <= 1 && std::abs(a.y - b.y) <= 1 && a != b;
}

}  // namespace

void remove_retraced_steps(std::vector<LatticePoint>& ring) {
  dedupe_cyclic(ring);
  bool changed = true;
  while (changed && ring.size() >= 3) {
    changed = false;
    std::vector<LatticePoint> out;
    out.reserve(ring.size());
    for (const LatticePoint& p : ring) {
      // Stack-based: A B A collapses to A as soon as the second A arrives.
      if (out.size() >= 2 && out[out.size() - 2] == p) {
        out.pop_back();
        changed = true;
        continue;
      }
      if (out.empty() || out.back() != p) out.push_back(p);
    }
    // Spikes across the wrap-around point.
    while (out.size() >= 3) {
      const size_t n = out.size();
      if (out[n - 1] == out[1]) {  // ... X | S X ... : the start S is the tip of a spike
        out.erase(out.begin());
        changed = true;
      } else if (out[n - 2] == out[0]) {  // ... S T | S ... : the last T is the tip
        out.pop_back();
        changed = true;
      } else {
        break;
      }
      dedupe_cyclic(out);
    }
    dedupe_cyclic(out);
    ring = std::move(out);
  }
  if (ring.size() < 3) {
    ring.clear();  // nothing that encloses an area is left
  }
}

std::vector<LatticePoint> resample_onto_lattice(const std::vector<cv::Point2d>& outline_mm, double step_mm) {
  if (!(step_mm > 0.0)) {
    throw std::invalid_argument("step_mm must be positive");
  }
  std::vector<LatticePoint> ring;
  const size_t n = outline_mm.size();
  if (n < 3) {
    return ring;
  }
  std::vector<std::pair<double, LatticePoint>> crossings;
  for (size_t i = 0; i < n; ++i) {
    const cv::Point2d p = outline_mm[i] / step_mm;
    const cv::Point2d q = outline_mm[(i + 1) % n] / step_mm;
    const cv::Point2d d = q - p;
    crossings.clear();
    if (d.x != 0.0) {
      const double lo = std::min(p.x, q.x);
      const double hi = std::max(p.x, q.x);
      for (double x = std::ceil(lo); x <= hi; x += 1.0) {
        const double t = (x - p.x) / d.x;
        if (t < 0.0 || t >= 1.0) continue;
        crossings.emplace_back(t, LatticePoint(static_cast<int>(x), round_half_up(p.y + t * d.y)));
      }
    }
    if (d.y != 0.0) {
      const double lo = std::min(p.y, q.y);
      const double hi = std::max(p.y, q.y);
      for (double y = std::ceil(lo); y <= hi; y += 1.0) {
        const double t = (y - p.y) / d.y;
        if (t < 0.0 || t >= 1.0) continue;
        crossings.emplace_back(t, LatticePoint(round_half_up(p.x + t * d.x), static_cast<int>(y)));
      }
    }
    std::sort(crossings.begin(), crossings.end(),
              [](const auto& a, const auto& b) { return a.first < b.first; });
    for (const auto& crossing : crossings) {
      if (ring.empty() || ring.back() != crossing.second) ring.push_back(crossing.second);
    }
  }
  remove_retraced_steps(ring);
  // Floating-point ties can, very rarely, leave two consecutive points two cells apart; bridge them.
  std::vector<LatticePoint> connected;
  connected.reserve(ring.size());
  for (size_t i = 0; i < ring.size(); ++i) {
    const LatticePoint a = ring[i];
    const LatticePoint b = ring[(i + 1) % ring.size()];
    connected.push_back(a);
    LatticePoint at = a;
    while (std::abs(b.x - at.x) > 1 || std::abs(b.y - at.y) > 1) {
      at.x += (b.x > at.x) - (b.x < at.x);
      at.y += (b.y > at.y) - (b.y < at.y);
      connected.push_back(at);
    }
  }
  remove_retraced_steps(connected);
  return connected;
}

double signed_area2(const std::vector<LatticePoint>& ring) {
  double area2 = 0.0;
  for (size_t i = 0; i < ring.size(); ++i) {
    const LatticePoint a = ring[i];
    const LatticePoint b = ring[(i + 1) % ring.size()];
    area2 += static_cast<double>(a.x) * b.y - static_cast<double>(b.x) * a.y;
  }
  return area2;
}

std::vector<LatticePoint> orient_from_leftmost(std::vector<LatticePoint> ring, PathDirection direction) {
  if (ring.empty()) {
    return ring;
  }
  const bool clockwise = direction == PathDirection::kClockwise;
  const double area2 = signed_area2(ring);
  if ((clockwise && area2 > 0) || (!clockwise && area2 < 0)) {
    std::reverse(ring.begin(), ring.end());
  }
  size_t start = 0;
  for (size_t i = 1; i < ring.size(); ++i) {
    const LatticePoint p = ring[i];
    const LatticePoint s = ring[start];
    if (p.x < s.x || (p.x == s.x && (clockwise ? p.y < s.y : p.y > s.y))) {
      start = i;
    }
  }
  std::rotate(ring.begin(), ring.begin() + static_cast<std::ptrdiff_t>(start), ring.end());
  return ring;
}

std::vector<DirectionCode> codes_for_ring(const std::vector<LatticePoint>& ring) {
  std::vector<DirectionCode> codes;
  codes.reserve(ring.size());
  for (size_t i = 0; i < ring.size(); ++i) {
    const LatticePoint a = ring[i];
    const LatticePoint b = ring[(i + 1) % ring.size()];
    DirectionCode code = DirectionCode::kStop;
    if (!adjacent(a, b) || !code_for_delta(b.x - a.x, b.y - a.y, &code)) {
      throw std::invalid_argument("lattice ring is not 8-connected at point " + std::to_string(i));
    }
    codes.push_back(code);
  }
  return codes;
}

std::vector<LatticePoint> integrate_codes(LatticePoint start, const std::vector<DirectionCode>& codes) {
  std::vector<LatticePoint> points;
  points.reserve(codes.size() + 1);
  points.push_back(start);
  for (const DirectionCode code : codes) {
    const StepDelta delta = delta_of(code);
    points.emplace_back(points.back().x + delta.dx, points.back().y + delta.dy);
  }
  return points;
}

}  // namespace autoseal::vision
