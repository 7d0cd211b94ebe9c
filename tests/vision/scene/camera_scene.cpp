#include "camera_scene.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>
#include <utility>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "autoseal/registration/field_mat.h"
#include "autoseal/registration/field_mat_drawing.h"

namespace autoseal::scene {

namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kInf = std::numeric_limits<double>::infinity();

double radians(double degrees) { return degrees * kPi / 180.0; }

[[noreturn]] void refuse(const std::string& what) { throw std::invalid_argument("camera scene: " + what); }

cv::Matx33d rot_x(double a) {
  const double c = std::cos(a), s = std::sin(a);
  return {1, 0, 0, 0, c, -s, 0, s, c};
}
cv::Matx33d rot_y(double a) {
  const double c = std::cos(a), s = std::sin(a);
  return {c, 0, s, 0, 1, 0, -s, 0, c};
}
cv::Matx33d rot_z(double a) {
  const double c = std::cos(a), s = std::sin(a);
  return {c, -s, 0, s, c, 0, 0, 0, 1};
}

cv::Matx33d rotation_of(const TablePose& pose) {
  cv::Matx33d r;
  cv::Rodrigues(pose.rvec, r);
  return r;
}

TablePose pose_from(const cv::Matx33d& r, const cv::Vec3d& t) {
  TablePose pose;
  cv::Rodrigues(r, pose.rvec);
  pose.tvec = t;
  return pose;
}

double cross(cv::Point2d a, cv::Point2d b) { return a.x * b.y - a.y * b.x; }

// OpenCV's lens model (k1 k2 p1 p2 [k3 [k4 k5 k6]]) with its inverse, checked against
// cv::projectPoints where it is built.
class Lens {
 public:
  explicit Lens(const CameraModel& camera) {
    const cv::Matx33d& k = camera.camera_matrix;
    if (camera.image_size.width < 16 || camera.image_size.height < 16 || camera.image_size.width > 12000 ||
        camera.image_size.height > 12000) {
      refuse("camera.image_size must be 16 to 12000 px on a side");
    }
    if (!(k(0, 0) > 0 && k(1, 1) > 0) || k(0, 1) != 0 || k(1, 0) != 0 || k(2, 0) != 0 || k(2, 1) != 0 ||
        k(2, 2) != 1 || !std::isfinite(k(0, 2)) || !std::isfinite(k(1, 2))) {
      refuse("camera.camera_matrix must be [fx 0 cx; 0 fy cy; 0 0 1] with fx, fy > 0");
    }
    fx_ = k(0, 0);
    fy_ = k(1, 1);
    cx_ = k(0, 2);
    cy_ = k(1, 2);
    if (!camera.distortion.empty()) {
      cv::Mat d;
      camera.distortion.convertTo(d, CV_64F);
      if (d.total() != 4 && d.total() != 5 && d.total() != 8) {
        refuse("camera.distortion must have 0, 4, 5 or 8 coefficients (k1 k2 p1 p2 [k3 [k4 k5 k6]]), got " +
               std::to_string(d.total()));
      }
      d = d.reshape(1, 1);
      for (int i = 0; i < d.cols; ++i) {
        if (!std::isfinite(d.at<double>(i))) refuse("camera.distortion has a coefficient that is not finite");
        c_[static_cast<size_t>(i)] = d.at<double>(i);
      }
      distortion_ = d;
    } else {
      distortion_ = cv::Mat::zeros(1, 4, CV_64F);
    }
  }

  // Normalized, undistorted image coordinates -> pixel.
  cv::Point2d distort(cv::Point2d p) const {
    const double x = p.x, y = p.y;
    const double r2 = x * x + y * y;
    const double radial = (1 + r2 * (c_[0] + r2 * (c_[1] + r2 * c_[4]))) / (1 + r2 * (c_[5] + r2 * (c_[6] + r2 * c_[7])));
    const double xd = x * radial + 2 * c_[2] * x * y + c_[3] * (r2 + 2 * x * x);
    const double yd = y * radial + c_[2] * (r2 + 2 * y * y) + 2 * c_[3] * x * y;
    return {fx_ * xd + cx_, fy_ * yd + cy_};
  }

  // Pixel -> normalized undistorted coordinates by Newton's method from `guess`; false if it does not
  // converge to 1e-7 px.
  bool undistort(cv::Point2d pixel, cv::Point2d& p) const {
    constexpr double h = 1e-7;
    for (int iteration = 0; iteration < 30; ++iteration) {
      const cv::Point2d f = distort(p) - pixel;
      if (std::hypot(f.x, f.y) < 1e-7) return true;
      const cv::Point2d dx = (distort(p + cv::Point2d(h, 0)) - distort(p)) / h;
      const cv::Point2d dy = (distort(p + cv::Point2d(0, h)) - distort(p)) / h;
      const double det = dx.x * dy.y - dy.x * dx.y;
      if (!(std::abs(det) > 0)) return false;
      p.x -= (dy.y * f.x - dy.x * f.y) / det;
      p.y -= (-dx.y * f.x + dx.x * f.y) / det;
    }
    return std::hypot(distort(p).x - pixel.x, distort(p).y - pixel.y) < 1e-7;
  }

  cv::Mat camera_matrix() const { return (cv::Mat_<double>(3, 3) << fx_, 0, cx_, 0, fy_, cy_, 0, 0, 1); }
  const cv::Mat& distortion() const { return distortion_; }

 private:
  double fx_ = 0, fy_ = 0, cx_ = 0, cy_ = 0;
  std::array<double, 8> c_{};
  cv::Mat distortion_;
};

// The undistorted ray (normalized coordinates, z = 1) through any point of the image: exact at the
// nodes of a grid every `step` px over [-1, width] x [-1, height], bilinear between them; the step is
// the coarsest whose interpolation error stays below 0.002 px.
class RayMap {
 public:
  explicit RayMap(const CameraModel& camera) : lens_(camera) {
    for (step_ = 4; step_ >= 1; step_ /= 2) {
      build(camera.image_size);
      if (interpolation_error_px(camera.image_size) < 0.002) return;
    }
    refuse("the camera's distortion is too strong to be inverted smoothly over the image");
  }

  cv::Point2d at(double u, double v) const {
    const double gx = (u + 1.0) / step_;
    const double gy = (v + 1.0) / step_;
    const int i = std::clamp(static_cast<int>(std::floor(gx)), 0, nx_ - 2);
    const int j = std::clamp(static_cast<int>(std::floor(gy)), 0, ny_ - 2);
    const double fx = gx - i;
    const double fy = gy - j;
    const cv::Point2d* row0 = &nodes_[static_cast<size_t>(j) * static_cast<size_t>(nx_) + static_cast<size_t>(i)];
    const cv::Point2d* row1 = row0 + nx_;
    return (row0[0] * (1 - fx) + row0[1] * fx) * (1 - fy) + (row1[0] * (1 - fx) + row1[1] * fx) * fy;
  }

  const Lens& lens() const { return lens_; }

 private:
  void build(cv::Size size) {
    nx_ = (size.width + 1) / step_ + 2;
    ny_ = (size.height + 1) / step_ + 2;
    std::vector<cv::Point2d> pixels;
    pixels.reserve(static_cast<size_t>(nx_) * static_cast<size_t>(ny_));
    for (int j = 0; j < ny_; ++j) {
      for (int i = 0; i < nx_; ++i) pixels.emplace_back(-1.0 + i * step_, -1.0 + j * step_);
    }
    // cv::undistortPoints' fixed-point iteration for the start, Newton's method for the last digits.
    cv::undistortPoints(pixels, nodes_, lens_.camera_matrix(), lens_.distortion(), cv::noArray(), cv::noArray(),
                        cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 100, 1e-12));
    for (size_t n = 0; n < pixels.size(); ++n) {
      if (!lens_.undistort(pixels[n], nodes_[n])) {
        refuse("the camera's distortion cannot be inverted at pixel (" + std::to_string(pixels[n].x) + ", " +
               std::to_string(pixels[n].y) + ")");
      }
    }
    std::vector<cv::Point3d> rays;
    rays.reserve(nodes_.size());
    for (const cv::Point2d& p : nodes_) rays.emplace_back(p.x, p.y, 1.0);
    std::vector<cv::Point2d> back;
    cv::projectPoints(rays, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), lens_.camera_matrix(), lens_.distortion(), back);
    for (size_t n = 0; n < back.size(); ++n) {
      if (std::hypot(back[n].x - pixels[n].x, back[n].y - pixels[n].y) > 1e-4) {
        refuse("internal: the lens model disagrees with cv::projectPoints");
      }
    }
  }

  double interpolation_error_px(cv::Size size) const {
    double worst = 0.0;
    // Distortion bends most toward the border: check the cells along it and along the diagonals.
    auto check = [&](double u, double v) {
      const cv::Point2d d = lens_.distort(at(u, v));
      worst = std::max(worst, std::hypot(d.x - u, d.y - v));
    };
    const double w = size.width, h = size.height;
    for (double t = 0.5; t < 1.0 * std::max(w, h); t += step_) {
      const double a = step_ / 2.0 + t;
      check(std::min(a, w - 0.5), -0.5 + step_ / 2.0);
      check(std::min(a, w - 0.5), h - 0.5 - step_ / 2.0);
      check(-0.5 + step_ / 2.0, std::min(a, h - 0.5));
      check(w - 0.5 - step_ / 2.0, std::min(a, h - 0.5));
      check(std::min(a, w - 0.5), std::min(a * h / w, h - 0.5));
    }
    return worst;
  }

  Lens lens_;
  int step_ = 4;
  int nx_ = 0, ny_ = 0;
  std::vector<cv::Point2d> nodes_;
};

// Ray geometry in one frame (field or board): the camera centre and the ray through (x, y, 1).
struct RayFrame {
  explicit RayFrame(const TablePose& frame_to_camera) {
    rt = rotation_of(frame_to_camera).t();
    centre = -(rt * frame_to_camera.tvec);
  }
  cv::Vec3d direction(cv::Point2d n) const { return rt * cv::Vec3d(n.x, n.y, 1.0); }
  cv::Matx33d rt;
  cv::Vec3d centre;
};

// A closed polygon with a uniform grid of cells over it, each listing the edges that pass near it and
// whether its centre is inside: point-in-polygon and first-crossing queries cost a few edges each.
class PolygonGrid {
 public:
  explicit PolygonGrid(std::vector<cv::Point2d> outline) : v_(std::move(outline)) {
    const size_t n = v_.size();
    double min_x = kInf, min_y = kInf, max_x = -kInf, max_y = -kInf;
    for (const cv::Point2d& p : v_) {
      min_x = std::min(min_x, p.x);
      min_y = std::min(min_y, p.y);
      max_x = std::max(max_x, p.x);
      max_y = std::max(max_y, p.y);
    }
    cell_ = std::max({2.0, (max_x - min_x) / 400.0, (max_y - min_y) / 400.0});
    // The grid is offset by an odd fraction of a cell: with a cell centre exactly on an edge (an
    // axis-parallel edge at a whole mm, 2 mm cells from a whole-mm corner) its inside flag is
    // ambiguous, and the whole cell came out flipped (a 1 mm strip of wall inside the top face).
    x0_ = min_x - 1.0137 * cell_;
    y0_ = min_y - 1.0291 * cell_;
    nx_ = static_cast<int>(std::ceil((max_x - min_x) / cell_)) + 2;
    ny_ = static_cast<int>(std::ceil((max_y - min_y) / cell_)) + 2;
    x1_ = x0_ + nx_ * cell_;
    y1_ = y0_ + ny_ * cell_;

    double area2 = 0.0;
    for (size_t i = 0; i < n; ++i) area2 += cross(v_[i], v_[(i + 1) % n]);
    const bool counter_clockwise = area2 > 0;
    std::vector<std::pair<int, int>> cell_edge;
    for (size_t e = 0; e < n; ++e) {
      const cv::Point2d a = v_[e];
      const cv::Point2d b = v_[(e + 1) % n];
      const cv::Point2d d = b - a;
      const double length = std::hypot(d.x, d.y);
      normal_.push_back(counter_clockwise ? cv::Point2d(d.y, -d.x) / length : cv::Point2d(-d.y, d.x) / length);
      start_s_.push_back(perimeter_);
      perimeter_ += length;
      const int samples = static_cast<int>(std::ceil(length / (cell_ / 4))) + 1;
      for (int s = 0; s <= samples; ++s) {
        const cv::Point2d p = a + d * (static_cast<double>(s) / samples);
        const int ci = static_cast<int>((p.x - x0_) / cell_);
        const int cj = static_cast<int>((p.y - y0_) / cell_);
        for (int j = std::max(0, cj - 1); j <= std::min(ny_ - 1, cj + 1); ++j) {
          for (int i = std::max(0, ci - 1); i <= std::min(nx_ - 1, ci + 1); ++i) {
            cell_edge.emplace_back(j * nx_ + i, static_cast<int>(e));
          }
        }
      }
    }
    std::sort(cell_edge.begin(), cell_edge.end());
    cell_edge.erase(std::unique(cell_edge.begin(), cell_edge.end()), cell_edge.end());
    first_.assign(static_cast<size_t>(nx_) * static_cast<size_t>(ny_) + 1, 0);
    for (const auto& ce : cell_edge) ++first_[static_cast<size_t>(ce.first) + 1];
    for (size_t c = 1; c < first_.size(); ++c) first_[c] += first_[c - 1];
    for (const auto& ce : cell_edge) edges_.push_back(ce.second);

    // Whether each cell's centre is inside: crossings of a horizontal line (half-open rule).
    centre_inside_.assign(static_cast<size_t>(nx_) * static_cast<size_t>(ny_), 0);
    std::vector<double> xs;
    for (int j = 0; j < ny_; ++j) {
      const double y = y0_ + (j + 0.5) * cell_;
      xs.clear();
      for (size_t e = 0; e < n; ++e) {
        const cv::Point2d a = v_[e];
        const cv::Point2d b = v_[(e + 1) % n];
        if ((a.y > y) != (b.y > y)) xs.push_back(a.x + (y - a.y) * (b.x - a.x) / (b.y - a.y));
      }
      std::sort(xs.begin(), xs.end());
      for (int i = 0; i < nx_; ++i) {
        const double x = x0_ + (i + 0.5) * cell_;
        const auto crossings = std::lower_bound(xs.begin(), xs.end(), x) - xs.begin();
        centre_inside_[static_cast<size_t>(j * nx_ + i)] = static_cast<uint8_t>(crossings % 2);
      }
    }
  }

  bool may_touch(double min_x, double min_y, double max_x, double max_y) const {
    return max_x >= x0_ && min_x <= x1_ && max_y >= y0_ && min_y <= y1_;
  }

  bool inside(cv::Point2d p) const {
    if (p.x <= x0_ || p.x >= x1_ || p.y <= y0_ || p.y >= y1_) return false;
    const int i = std::min(nx_ - 1, static_cast<int>((p.x - x0_) / cell_));
    const int j = std::min(ny_ - 1, static_cast<int>((p.y - y0_) / cell_));
    const int c = j * nx_ + i;
    bool in = centre_inside_[static_cast<size_t>(c)] != 0;
    const cv::Point2d centre(x0_ + (i + 0.5) * cell_, y0_ + (j + 0.5) * cell_);
    for (int k = first_[static_cast<size_t>(c)]; k < first_[static_cast<size_t>(c) + 1]; ++k) {
      const size_t e = static_cast<size_t>(edges_[static_cast<size_t>(k)]);
      const cv::Point2d a = v_[e];
      const cv::Point2d b = v_[(e + 1) % v_.size()];
      const bool p_side = cross(b - a, p - a) > 0;
      const bool c_side = cross(b - a, centre - a) > 0;
      if (p_side == c_side) continue;
      if ((cross(centre - p, a - p) > 0) != (cross(centre - p, b - p) > 0)) in = !in;
    }
    return in;
  }

  // The first crossing of the segment a -> b with the outline: its parameter along the segment and
  // the edge and the parameter along that edge. False if the segment does not cross.
  bool first_crossing(cv::Point2d a, cv::Point2d b, double& tau, int& edge, double& sigma) const {
    const cv::Point2d d = b - a;
    // Clip to the grid (Liang-Barsky).
    double t0 = 0.0, t1 = 1.0;
    auto clip = [&](double p, double q) {
      if (p == 0) return q >= 0;
      const double r = q / p;
      if (p < 0) {
        t0 = std::max(t0, r);
      } else {
        t1 = std::min(t1, r);
      }
      return t0 <= t1;
    };
    if (!clip(-d.x, a.x - x0_) || !clip(d.x, x1_ - a.x) || !clip(-d.y, a.y - y0_) || !clip(d.y, y1_ - a.y)) return false;
    const cv::Point2d start = a + d * t0;
    int i = std::clamp(static_cast<int>((start.x - x0_) / cell_), 0, nx_ - 1);
    int j = std::clamp(static_cast<int>((start.y - y0_) / cell_), 0, ny_ - 1);
    const int step_i = d.x > 0 ? 1 : -1;
    const int step_j = d.y > 0 ? 1 : -1;
    double t_max_x = d.x != 0 ? (x0_ + (i + (d.x > 0 ? 1 : 0)) * cell_ - a.x) / d.x : kInf;
    double t_max_y = d.y != 0 ? (y0_ + (j + (d.y > 0 ? 1 : 0)) * cell_ - a.y) / d.y : kInf;
    const double t_delta_x = d.x != 0 ? cell_ / std::abs(d.x) : kInf;
    const double t_delta_y = d.y != 0 ? cell_ / std::abs(d.y) : kInf;
    double best = kInf;
    for (int guard = 0; guard < nx_ + ny_ + 4; ++guard) {
      const int c = j * nx_ + i;
      for (int k = first_[static_cast<size_t>(c)]; k < first_[static_cast<size_t>(c) + 1]; ++k) {
        const int e = edges_[static_cast<size_t>(k)];
        const cv::Point2d p = v_[static_cast<size_t>(e)];
        const cv::Point2d q = v_[(static_cast<size_t>(e) + 1) % v_.size()];
        const cv::Point2d ed = q - p;
        const double denom = cross(d, ed);
        if (denom == 0) continue;
        const double t = cross(p - a, ed) / denom;
        const double s = cross(p - a, d) / denom;
        if (t >= 0 && t <= 1 && s >= 0 && s <= 1 && t < best) {
          best = t;
          edge = e;
          sigma = s;
        }
      }
      const double t_exit = std::min(t_max_x, t_max_y);
      if (best <= t_exit || t_exit > t1) break;
      if (t_max_x < t_max_y) {
        i += step_i;
        t_max_x += t_delta_x;
      } else {
        j += step_j;
        t_max_y += t_delta_y;
      }
      if (i < 0 || i >= nx_ || j < 0 || j >= ny_) break;
    }
    if (best > 1) return false;
    tau = best;
    return true;
  }

  const cv::Point2d& normal(int edge) const { return normal_[static_cast<size_t>(edge)]; }
  double start_s(int edge) const { return start_s_[static_cast<size_t>(edge)]; }
  double length(int edge) const {
    const size_t e = static_cast<size_t>(edge);
    const cv::Point2d d = v_[(e + 1) % v_.size()] - v_[e];
    return std::hypot(d.x, d.y);
  }
  double perimeter() const { return perimeter_; }
  cv::Rect2d bounds() const { return {x0_ + cell_, y0_ + cell_, x1_ - x0_ - 2 * cell_, y1_ - y0_ - 2 * cell_}; }

 private:
  std::vector<cv::Point2d> v_;
  std::vector<cv::Point2d> normal_;  // outward, unit
  std::vector<double> start_s_;      // arc length at the edge's first vertex
  double perimeter_ = 0.0;
  double cell_ = 2.0, x0_ = 0, y0_ = 0, x1_ = 0, y1_ = 0;
  int nx_ = 0, ny_ = 0;
  std::vector<int> first_;
  std::vector<int> edges_;
  std::vector<uint8_t> centre_inside_;
};

// A smooth random field sampled on a grid (two octaves of interpolated noise), bilinear between.
class NoiseField {
 public:
  NoiseField() = default;
  NoiseField(cv::Rect2d area, double spacing, double coarse_cell, double fine_cell, cv::RNG& rng)
      : x0_(area.x), y0_(area.y), spacing_(spacing) {
    const cv::Size size(std::max(2, static_cast<int>(std::ceil(area.width / spacing)) + 2),
                        std::max(2, static_cast<int>(std::ceil(area.height / spacing)) + 2));
    grid_ = octave(size, coarse_cell / spacing, rng) + octave(size, fine_cell / spacing, rng) * 0.4;
  }
  double at(double x, double y) const {
    if (grid_.empty()) return 0.0;
    const double gx = std::clamp((x - x0_) / spacing_, 0.0, grid_.cols - 1.001);
    const double gy = std::clamp((y - y0_) / spacing_, 0.0, grid_.rows - 1.001);
    const int i = static_cast<int>(gx), j = static_cast<int>(gy);
    const double fx = gx - i, fy = gy - j;
    const float* r0 = grid_.ptr<float>(j) + i;
    const float* r1 = grid_.ptr<float>(j + 1) + i;
    return (static_cast<double>(r0[0]) * (1 - fx) + static_cast<double>(r0[1]) * fx) * (1 - fy) +
           (static_cast<double>(r1[0]) * (1 - fx) + static_cast<double>(r1[1]) * fx) * fy;
  }

 private:
  static cv::Mat octave(cv::Size size, double cell, cv::RNG& rng) {
    const cv::Size coarse(std::max(2, static_cast<int>(size.width / cell)), std::max(2, static_cast<int>(size.height / cell)));
    cv::Mat noise(coarse, CV_32F);
    rng.fill(noise, cv::RNG::NORMAL, 0.0, 1.0);
    cv::Mat out;
    cv::resize(noise, out, size, 0, 0, cv::INTER_CUBIC);
    return out;
  }
  double x0_ = 0, y0_ = 0, spacing_ = 1;
  cv::Mat grid_;
};

struct Sample {
  float value = 0.0f;
  int id = 0;           // what was hit: pixels whose neighbours differ are supersampled
  bool detail = false;  // texture detail near the hit: supersample this pixel
};

// Casts one ray per pixel centre, then s x s rays in every pixel on a boundary between ids or with
// texture detail. `shade(normalized ray)` returns a Sample. Returns the linear grey image (CV_32F)
// and the centre ids (CV_32S).
template <class Shade>
std::pair<cv::Mat, cv::Mat> cast_rays(const RayMap& rays, cv::Size size, int ss, const Shade& shade) {
  cv::Mat value(size, CV_32F);
  cv::Mat ids(size, CV_32S);
  cv::Mat detail(size, CV_8U);
  cv::parallel_for_(cv::Range(0, size.height), [&](const cv::Range& range) {
    for (int v = range.start; v < range.end; ++v) {
      float* out = value.ptr<float>(v);
      int* id = ids.ptr<int>(v);
      uchar* det = detail.ptr<uchar>(v);
      for (int u = 0; u < size.width; ++u) {
        const Sample s = shade(rays.at(u, v));
        out[u] = s.value;
        id[u] = s.id;
        det[u] = s.detail ? 1 : 0;
      }
    }
  });
  if (ss > 1) {
    cv::Mat refined = value.clone();
    cv::parallel_for_(cv::Range(0, size.height), [&](const cv::Range& range) {
      for (int v = range.start; v < range.end; ++v) {
        float* out = refined.ptr<float>(v);
        for (int u = 0; u < size.width; ++u) {
          bool boundary = detail.at<uchar>(v, u) != 0;
          const int here = ids.at<int>(v, u);
          for (int dv = -1; dv <= 1 && !boundary; ++dv) {
            for (int du = -1; du <= 1 && !boundary; ++du) {
              const int vv = v + dv, uu = u + du;
              if (vv >= 0 && vv < size.height && uu >= 0 && uu < size.width && ids.at<int>(vv, uu) != here) boundary = true;
            }
          }
          if (!boundary) continue;
          double sum = 0.0;
          for (int j = 0; j < ss; ++j) {
            for (int i = 0; i < ss; ++i) {
              sum += static_cast<double>(shade(rays.at(u + (i + 0.5) / ss - 0.5, v + (j + 0.5) / ss - 0.5)).value);
            }
          }
          out[u] = static_cast<float>(sum / (ss * ss));
        }
      }
    });
    value = refined;
  }
  return {value, ids};
}

// Vignetting, lens softness, sensor noise, a cool metallic tint (as scene.cpp), JPEG.
cv::Mat develop(cv::Mat linear, double light, double vignetting, double blur_sigma, double noise_sigma,
                int jpeg_quality, cv::RNG& rng) {
  const cv::Size size = linear.size();
  const double half_diagonal2 = (size.width * size.width + size.height * size.height) / 4.0;
  for (int v = 0; v < size.height; ++v) {
    float* row = linear.ptr<float>(v);
    const double dv = v - size.height / 2.0;
    for (int u = 0; u < size.width; ++u) {
      const double du = u - size.width / 2.0;
      row[u] = static_cast<float>(static_cast<double>(row[u]) * light * (1.0 - vignetting * (du * du + dv * dv) / half_diagonal2));
    }
  }
  if (blur_sigma > 0) cv::GaussianBlur(linear, linear, cv::Size(), blur_sigma, blur_sigma);
  if (noise_sigma > 0) {
    cv::Mat noise(size, CV_32F);
    rng.fill(noise, cv::RNG::NORMAL, 0.0, noise_sigma);
    linear += noise;
  }
  cv::Mat grey8;
  linear.convertTo(grey8, CV_8U);
  cv::Mat channels[3];
  grey8.convertTo(channels[0], CV_8U, 1.06, 0);
  channels[1] = grey8;
  grey8.convertTo(channels[2], CV_8U, 0.94, 0);
  cv::Mat image;
  cv::merge(channels, 3, image);
  if (jpeg_quality > 0) {
    std::vector<uchar> bytes;
    cv::imencode(".jpg", image, bytes, {cv::IMWRITE_JPEG_QUALITY, jpeg_quality});
    image = cv::imdecode(bytes, cv::IMREAD_COLOR);
  }
  return image;
}

void check_common(int supersampling, double noise_sigma, int jpeg_quality, double light, double blur_sigma) {
  if (supersampling < 1 || supersampling > 8) refuse("supersampling must be 1 to 8");
  if (!(noise_sigma >= 0 && noise_sigma <= 50)) refuse("noise_sigma must be 0 to 50 grey levels");
  if (jpeg_quality < 0 || jpeg_quality > 100) refuse("jpeg_quality must be 0 (none) to 100");
  if (!(light > 0 && light <= 4)) refuse("light must be in (0, 4]");
  if (!(blur_sigma >= 0 && blur_sigma <= 5)) refuse("blur_sigma_px must be 0 to 5");
}

void check_pose(const TablePose& pose, const char* name) {
  for (int i = 0; i < 3; ++i) {
    if (!std::isfinite(pose.rvec[i]) || !std::isfinite(pose.tvec[i])) refuse(std::string(name) + " is not finite");
  }
}

// The mat's picture at the resolution the render needs, with a mask of where it has detail.
struct MatLevel {
  cv::Mat grey;     // CV_8U
  cv::Mat detail;   // CV_8U, non-zero within a pixel footprint of an edge of the drawing
  double sx = 0.0;  // texture px per mm
  double sy = 0.0;
};

constexpr int kIdNothing = 0, kIdTable = 1, kIdMat = 2, kIdTop = 3, kIdBoreHole = 4, kIdBoreChamfer = 5;
constexpr int kIdWall = 16;  // + the wall's group (edges between corners sharper than 15 degrees)

Surface surface_of(int id) {
  switch (id) {
    case kIdNothing: return Surface::kNothing;
    case kIdTable: return Surface::kTable;
    case kIdMat: return Surface::kMat;
    case kIdTop:
    case kIdBoreHole:
    case kIdBoreChamfer: return Surface::kTop;
    default: return Surface::kWall;
  }
}

}  // namespace

CameraModel webcam_1280x960() {
  CameraModel camera;
  camera.image_size = cv::Size(1280, 960);
  camera.camera_matrix = cv::Matx33d(910.0, 0, 646.5, 0, 910.0, 474.0, 0, 0, 1);
  camera.distortion = (cv::Mat_<double>(1, 5) << -0.30, 0.09, 0.0006, -0.0004, -0.012);
  return camera;
}

CameraModel camera_12mp() {
  CameraModel camera;
  camera.image_size = cv::Size(4000, 3000);
  camera.camera_matrix = cv::Matx33d(3450.0, 0, 2012.0, 0, 3450.0, 1489.0, 0, 0, 1);
  camera.distortion = (cv::Mat_<double>(1, 5) << -0.06, 0.02, 0.0, 0.0, 0.0);
  return camera;
}

CameraModel camera_320x240() {
  CameraModel camera;
  camera.image_size = cv::Size(320, 240);
  camera.camera_matrix = cv::Matx33d(276.0, 0, 161.5, 0, 276.0, 118.5, 0, 0, 1);
  camera.distortion = (cv::Mat_<double>(1, 5) << -0.12, 0.03, 0.0, 0.0, 0.0);
  return camera;
}

TablePose pose_looking_down(cv::Point3d position_mm, double tilt_toward_y_deg, double tilt_toward_x_deg, double yaw_deg) {
  // Looking straight down, image up toward +Y: camera x = +X, camera y = -Y, camera z = -Z.
  const cv::Matx33d down(1, 0, 0, 0, -1, 0, 0, 0, -1);
  const cv::Matx33d table_from_camera =
      rot_y(-radians(tilt_toward_x_deg)) * rot_x(radians(tilt_toward_y_deg)) * rot_z(radians(yaw_deg)) * down;
  const cv::Matx33d r = table_from_camera.t();
  return pose_from(r, -(r * cv::Vec3d(position_mm.x, position_mm.y, position_mm.z)));
}

TablePose pose_looking_at(cv::Point3d position_mm, cv::Point3d target_mm, double yaw_deg) {
  const cv::Vec3d c(position_mm.x, position_mm.y, position_mm.z);
  cv::Vec3d z = cv::Vec3d(target_mm.x, target_mm.y, target_mm.z) - c;
  if (cv::norm(z) < 1e-9) refuse("pose_looking_at: the target is the camera's position");
  z /= cv::norm(z);
  cv::Vec3d hint(0, -1, 0);  // the image's down toward -Y
  if (std::abs(z.dot(hint)) > 0.999) hint = cv::Vec3d(0, 0, -1);
  cv::Vec3d y = hint - z * z.dot(hint);
  y /= cv::norm(y);
  cv::Vec3d x = y.cross(z);
  const double a = radians(yaw_deg);
  const cv::Vec3d xr = x * std::cos(a) + y * std::sin(a);
  const cv::Vec3d yr = -x * std::sin(a) + y * std::cos(a);
  const cv::Matx33d r(xr[0], xr[1], xr[2], yr[0], yr[1], yr[2], z[0], z[1], z[2]);
  return pose_from(r, -(r * c));
}

cv::Point3d camera_centre(const TablePose& pose) {
  const cv::Vec3d c = -(rotation_of(pose).t() * pose.tvec);
  return {c[0], c[1], c[2]};
}

MatTexture field_mat_texture(double px_per_mm) { return {registration::draw_field_mat(px_per_mm), px_per_mm}; }

TablePose field_to_camera(const TablePose& table_to_camera, const MatPlacement& mat) {
  const cv::Matx33d r = rotation_of(table_to_camera);
  const cv::Matx33d m = rot_z(radians(mat.rotation_deg));
  return pose_from(r * m, r * cv::Vec3d(mat.translation_mm.x, mat.translation_mm.y, 0.0) + table_to_camera.tvec);
}

std::vector<cv::Point2d> project_points(const CameraModel& camera, const TablePose& pose,
                                        const std::vector<cv::Point3d>& points) {
  std::vector<cv::Point2d> out;
  if (points.empty()) return out;
  cv::Mat distortion = camera.distortion.empty() ? cv::Mat::zeros(1, 4, CV_64F) : camera.distortion;
  cv::projectPoints(points, pose.rvec, pose.tvec, cv::Mat(camera.camera_matrix), distortion, out);
  return out;
}

CameraScene render_camera_scene(const CameraSceneOptions& o) {
  check_common(o.supersampling, o.noise_sigma, o.jpeg_quality, o.light, o.blur_sigma_px);
  if (!(o.vignetting >= 0 && o.vignetting < 1)) refuse("vignetting must be in [0, 1)");
  if (!(o.table_level >= 0 && o.table_level <= 255)) refuse("table_level must be 0 to 255");
  check_pose(o.table_to_camera, "table_to_camera");
  if (!std::isfinite(o.mat_placement.rotation_deg) || !std::isfinite(o.mat_placement.translation_mm.x) ||
      !std::isfinite(o.mat_placement.translation_mm.y)) {
    refuse("mat_placement is not finite");
  }
  using registration::FieldMat;
  const double mat_w = FieldMat::kMaxX - FieldMat::kMinX;
  const double mat_h = FieldMat::kMaxY - FieldMat::kMinY;
  if (o.mat.image.empty() || (o.mat.image.type() != CV_8UC1 && o.mat.image.type() != CV_8UC3)) {
    refuse("mat.image must be a CV_8UC1 or CV_8UC3 drawing of the mat");
  }
  if (!(o.mat.px_per_mm > 0 && o.mat.px_per_mm <= 40)) refuse("mat.px_per_mm must be in (0, 40]");
  if (std::abs(o.mat.image.cols - mat_w * o.mat.px_per_mm) > 1.0 || std::abs(o.mat.image.rows - mat_h * o.mat.px_per_mm) > 1.0) {
    refuse("mat.image is " + std::to_string(o.mat.image.cols) + " x " + std::to_string(o.mat.image.rows) +
           " px, expected the 500 x 400 mm mat at mat.px_per_mm");
  }

  const RayMap rays(o.camera);
  CameraScene scene;
  scene.camera = o.camera;
  scene.table_to_camera = o.table_to_camera;
  scene.mat_placement = o.mat_placement;
  scene.field_to_camera = field_to_camera(o.table_to_camera, o.mat_placement);
  const RayFrame frame(scene.field_to_camera);
  if (frame.centre[2] <= 0) refuse("the camera is not above the table (z > 0)");
  cv::RNG rng(o.seed);

  // The part.
  const bool has_part = o.part.has_value();
  std::optional<PolygonGrid> polygon;
  std::vector<int> wall_group;
  NoiseField top_noise, wall_noise;
  double height = 0.0;
  if (has_part) {
    const PrismPart& part = *o.part;
    height = part.height_mm;
    if (part.outline_mm.size() < 3) refuse("part.outline_mm needs at least 3 points");
    for (const cv::Point2d& p : part.outline_mm) {
      if (!std::isfinite(p.x) || !std::isfinite(p.y)) refuse("part.outline_mm has a point that is not finite");
    }
    if (!(height > 0)) refuse("part.height_mm must be > 0");
    if (height >= frame.centre[2] - 10.0) refuse("part.height_mm must be at least 10 mm below the camera");
    if (!(part.top_level >= 0 && part.top_level <= 255 && part.wall_level >= 0 && part.wall_level <= 255)) {
      refuse("part.top_level and part.wall_level must be 0 to 255");
    }
    if (!(part.texture >= 0 && part.texture <= 60)) refuse("part.texture must be 0 to 60");
    std::vector<cv::Point2d> outline = part.outline_mm;
    if (outline.size() > 3 && outline.front() == outline.back()) outline.pop_back();
    const size_t n = outline.size();
    for (size_t e = 0; e < n; ++e) {
      if (outline[e] == outline[(e + 1) % n]) refuse("part.outline_mm repeats a point (" + std::to_string(e) + ")");
    }
    for (size_t e = 0; e < n; ++e) {
      for (size_t f = e + 2; f < n; ++f) {
        if (e == 0 && f == n - 1) continue;
        const cv::Point2d a = outline[e], b = outline[(e + 1) % n], c = outline[f], d = outline[(f + 1) % n];
        if ((cross(b - a, c - a) > 0) != (cross(b - a, d - a) > 0) && (cross(d - c, a - c) > 0) != (cross(d - c, b - c) > 0)) {
          refuse("part.outline_mm crosses itself (edges " + std::to_string(e) + " and " + std::to_string(f) + ")");
        }
      }
    }
    for (const Bore& bore : part.bores) {
      if (!(bore.radius_mm > 0) || !std::isfinite(bore.centre_mm.x) || !std::isfinite(bore.centre_mm.y)) {
        refuse("part.bores: a bore needs a finite centre and a radius > 0");
      }
    }
    scene.top_outline_mm = outline;
    scene.part_height_mm = height;
    polygon.emplace(outline);
    // Walls: a group per run of edges between corners sharper than 15 degrees.
    int group = 0;
    for (size_t e = 0; e < n; ++e) {
      if (e > 0) {
        const cv::Point2d n0 = polygon->normal(static_cast<int>(e - 1));
        const cv::Point2d n1 = polygon->normal(static_cast<int>(e));
        if (n0.dot(n1) < std::cos(radians(15.0))) ++group;
      }
      wall_group.push_back(group);
    }
    const cv::Rect2d b = polygon->bounds();
    top_noise = NoiseField(b, 0.25, 8.0, 1.5, rng);
    wall_noise = NoiseField(cv::Rect2d(0, 0, polygon->perimeter(), height), 0.5, 6.0, 1.5, rng);
  }

  // The mat's picture at the level of detail the pixels need: px per mm on the table from a grid of rays.
  double mm_per_px_min = kInf, mm_per_px_max = 0.0;
  cv::Point2d table_min(FieldMat::kMinX, FieldMat::kMinY), table_max(FieldMat::kMaxX, FieldMat::kMaxY);
  auto table_point = [&](double u, double v, cv::Point2d& p) {
    const cv::Vec3d d = frame.direction(rays.at(u, v));
    if (d[2] >= -1e-9) return false;
    const double s = -frame.centre[2] / d[2];
    p = cv::Point2d(frame.centre[0] + s * d[0], frame.centre[1] + s * d[1]);
    return true;
  };
  for (int j = 0; j <= 12; ++j) {
    for (int i = 0; i <= 16; ++i) {
      const double u = i * (o.camera.image_size.width - 2) / 16.0, v = j * (o.camera.image_size.height - 2) / 12.0;
      cv::Point2d p, px, py;
      if (!table_point(u, v, p) || !table_point(u + 1, v, px) || !table_point(u, v + 1, py)) continue;
      table_min = cv::Point2d(std::max(-5000.0, std::min(table_min.x, p.x)), std::max(-5000.0, std::min(table_min.y, p.y)));
      table_max = cv::Point2d(std::min(5000.0, std::max(table_max.x, p.x)), std::min(5000.0, std::max(table_max.y, p.y)));
      if (p.x < FieldMat::kMinX || p.x > FieldMat::kMaxX || p.y < FieldMat::kMinY || p.y > FieldMat::kMaxY) continue;
      const double a = std::hypot(px.x - p.x, px.y - p.y), b = std::hypot(py.x - p.x, py.y - p.y);
      mm_per_px_min = std::min({mm_per_px_min, a, b});
      mm_per_px_max = std::max({mm_per_px_max, a, b});
    }
  }
  if (!std::isfinite(mm_per_px_min)) mm_per_px_min = mm_per_px_max = 1.0;
  const NoiseField table_noise(cv::Rect2d(table_min.x, table_min.y, table_max.x - table_min.x, table_max.y - table_min.y),
                               std::max(1.0, std::max(table_max.x - table_min.x, table_max.y - table_min.y) / 2000.0), 40.0, 4.0, rng);
  MatLevel mat;
  if (o.mat.image.channels() == 3) {
    cv::cvtColor(o.mat.image, mat.grey, cv::COLOR_BGR2GRAY);
  } else {
    mat.grey = o.mat.image;
  }
  const int ss = o.supersampling;
  while (o.mat.px_per_mm * mm_per_px_min / ss * mat_w / mat.grey.cols >= 2.0 && mat.grey.cols > 64) {
    cv::Mat half;
    cv::resize(mat.grey, half, cv::Size((mat.grey.cols + 1) / 2, (mat.grey.rows + 1) / 2), 0, 0, cv::INTER_AREA);
    mat.grey = half;
  }
  mat.sx = mat.grey.cols / mat_w;
  mat.sy = mat.grey.rows / mat_h;
  {
    cv::Mat gradient;
    cv::morphologyEx(mat.grey, gradient, cv::MORPH_GRADIENT, cv::Mat());
    mat.detail = gradient > 16;
    const int radius = static_cast<int>(std::ceil(mat.sx * mm_per_px_max * 0.75)) + 1;
    cv::dilate(mat.detail, mat.detail, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(2 * radius + 1, 2 * radius + 1)));
  }

  const cv::Point2d light_xy = cv::Point2d(-1.0, 1.0) / std::sqrt(2.0);  // key light from the upper left
  const PrismPart* part = has_part ? &*o.part : nullptr;
  const cv::Vec3d c = frame.centre;

  auto shade_ground = [&](const cv::Vec3d& d) -> Sample {
    if (d[2] >= -1e-9) return {static_cast<float>(o.table_level * 0.5), kIdNothing, false};
    const double s = -c[2] / d[2];
    const double x = c[0] + s * d[0], y = c[1] + s * d[1];
    if (x > FieldMat::kMinX && x < FieldMat::kMaxX && y > FieldMat::kMinY && y < FieldMat::kMaxY) {
      const double gu = std::clamp((x - FieldMat::kMinX) * mat.sx - 0.5, 0.0, mat.grey.cols - 1.001);
      const double gv = std::clamp((FieldMat::kMaxY - y) * mat.sy - 0.5, 0.0, mat.grey.rows - 1.001);
      const int i = static_cast<int>(gu), j = static_cast<int>(gv);
      const double fu = gu - i, fv = gv - j;
      const uchar* r0 = mat.grey.ptr<uchar>(j) + i;
      const uchar* r1 = mat.grey.ptr<uchar>(j + 1) + i;
      const double t = (r0[0] * (1 - fu) + r0[1] * fu) * (1 - fv) + (r1[0] * (1 - fu) + r1[1] * fu) * fv;
      const int di = std::clamp(static_cast<int>((x - FieldMat::kMinX) * mat.sx), 0, mat.grey.cols - 1);
      const int dj = std::clamp(static_cast<int>((FieldMat::kMaxY - y) * mat.sy), 0, mat.grey.rows - 1);
      // Printed black is not black and white paper not 255 in a photo.
      return {static_cast<float>(18.0 + t * 0.82), kIdMat, mat.detail.at<uchar>(dj, di) != 0};
    }
    // The table: a faint mottle.
    return {static_cast<float>(o.table_level * (1.0 + 0.02 * table_noise.at(x, y))), kIdTable, false};
  };

  auto shade = [&](cv::Point2d n) -> Sample {
    const cv::Vec3d d = frame.direction(n);
    if (!part || d[2] >= 0) return shade_ground(d);
    // Where the ray is at the top's height and at the table.
    const double s_top = (height - c[2]) / d[2];
    const cv::Point2d top(c[0] + s_top * d[0], c[1] + s_top * d[1]);
    const double s_floor = -c[2] / d[2];
    const cv::Point2d floor(c[0] + s_floor * d[0], c[1] + s_floor * d[1]);
    if (!polygon->may_touch(std::min(top.x, floor.x), std::min(top.y, floor.y), std::max(top.x, floor.x), std::max(top.y, floor.y))) {
      return shade_ground(d);
    }
    if (polygon->inside(top)) {
      double level = part->top_level + part->texture * top_noise.at(top.x, top.y);
      int id = kIdTop;
      for (const Bore& bore : part->bores) {
        const double r = std::hypot(top.x - bore.centre_mm.x, top.y - bore.centre_mm.y);
        if (r < bore.radius_mm) {
          level = part->top_level * 0.22 + part->texture * 0.5 * top_noise.at(top.x, top.y);
          id = kIdBoreHole;
        } else if (r < bore.radius_mm + 1.5) {
          level = std::min(250.0, part->top_level + 35.0);
          id = kIdBoreChamfer;
        }
      }
      return {static_cast<float>(level), id, false};
    }
    double tau = 0, sigma = 0;
    int edge = 0;
    if (polygon->first_crossing(top, floor, tau, edge, sigma)) {
      const double z = height * (1.0 - tau);
      const cv::Point2d normal = polygon->normal(edge);
      const double facing = normal.dot(light_xy);
      const double arc = polygon->start_s(edge) + sigma * polygon->length(edge);
      const double level = part->wall_level * (0.6 + 0.3 * facing) * (0.85 + 0.15 * z / height) +
                           part->texture * wall_noise.at(arc, z);
      return {static_cast<float>(level), kIdWall + wall_group[static_cast<size_t>(edge)], false};
    }
    return shade_ground(d);
  };

  auto [linear, ids] = cast_rays(rays, o.camera.image_size, ss, shade);
  scene.surface.create(o.camera.image_size, CV_8U);
  for (int v = 0; v < ids.rows; ++v) {
    for (int u = 0; u < ids.cols; ++u) scene.surface.at<uchar>(v, u) = static_cast<uchar>(surface_of(ids.at<int>(v, u)));
  }
  scene.image = develop(linear, o.light, o.vignetting, o.blur_sigma_px, o.noise_sigma, o.jpeg_quality, rng);
  return scene;
}

TablePose board_pose_in_view(const CameraModel& camera, const ChessboardOptions& board, cv::Point2d centre_px,
                             double distance_mm, double tilt_x_deg, double tilt_y_deg, double roll_deg) {
  if (!(distance_mm > 0)) refuse("board_pose_in_view: distance_mm must be > 0");
  const Lens lens(camera);
  std::vector<cv::Point2d> in{centre_px}, out;
  cv::undistortPoints(in, out, lens.camera_matrix(), lens.distortion(), cv::noArray(), cv::noArray(),
                      cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 100, 1e-12));
  cv::Point2d n = out[0];
  if (!lens.undistort(centre_px, n)) refuse("board_pose_in_view: the lens cannot be inverted at centre_px");
  cv::Vec3d ray(n.x, n.y, 1.0);
  ray /= cv::norm(ray);
  const cv::Matx33d r = rot_z(radians(roll_deg)) * rot_x(radians(tilt_x_deg)) * rot_y(radians(tilt_y_deg));
  const cv::Vec3d board_centre((board.inner_corners.width - 1) * board.square_mm / 2.0,
                               (board.inner_corners.height - 1) * board.square_mm / 2.0, 0.0);
  return pose_from(r, ray * distance_mm - r * board_centre);
}

ChessboardView render_chessboard_view(const CameraModel& camera, const TablePose& board_to_camera,
                                      const ChessboardOptions& o) {
  check_common(o.supersampling, o.noise_sigma, o.jpeg_quality, o.light, o.blur_sigma_px);
  check_pose(board_to_camera, "board_to_camera");
  if (o.inner_corners.width < 2 || o.inner_corners.height < 2 || o.inner_corners.width > 50 || o.inner_corners.height > 50) {
    refuse("inner_corners must be 2 to 50 each way");
  }
  if (!(o.square_mm > 0 && o.square_mm <= 500)) refuse("square_mm must be in (0, 500]");
  if (!(o.background_level >= 0 && o.background_level <= 255)) refuse("background_level must be 0 to 255");
  const RayMap rays(camera);
  const RayFrame frame(board_to_camera);
  const cv::Vec3d c = frame.centre;
  const double sq = o.square_mm;
  const double x_min = -2 * sq, x_max = (o.inner_corners.width + 1) * sq;
  const double y_min = -2 * sq, y_max = (o.inner_corners.height + 1) * sq;
  auto shade = [&](cv::Point2d n) -> Sample {
    const cv::Vec3d d = frame.direction(n);
    if (d[2] == 0) return {static_cast<float>(o.background_level), 0, false};
    const double s = -c[2] / d[2];
    const double x = c[0] + s * d[0], y = c[1] + s * d[1];
    if (s <= 0 || x < x_min || x > x_max || y < y_min || y > y_max) {
      return {static_cast<float>(o.background_level), 0, false};
    }
    // Paper under a light that falls off a little across the board.
    const double light = 1.0 - 0.12 * (x - x_min) / (x_max - x_min) - 0.05 * (y - y_min) / (y_max - y_min);
    const bool in_squares = x >= -sq && x < o.inner_corners.width * sq && y >= -sq && y < o.inner_corners.height * sq;
    if (in_squares) {
      const long i = static_cast<long>(std::floor(x / sq)), j = static_cast<long>(std::floor(y / sq));
      if ((i + j) % 2 == 0) return {static_cast<float>(28.0 * light), 2, false};
    }
    return {static_cast<float>(215.0 * light), 1, false};
  };
  ChessboardView view;
  auto [linear, ids] = cast_rays(rays, camera.image_size, o.supersampling, shade);
  (void)ids;
  cv::RNG rng(o.seed);
  view.image = develop(linear, o.light, 0.1, o.blur_sigma_px, o.noise_sigma, o.jpeg_quality, rng);
  std::vector<cv::Point3d> corners;
  for (int r = 0; r < o.inner_corners.height; ++r) {
    for (int col = 0; col < o.inner_corners.width; ++col) {
      corners.emplace_back(col * sq, r * sq, 0.0);
      view.object_points.emplace_back(static_cast<float>(col * sq), static_cast<float>(r * sq), 0.0f);
    }
  }
  const cv::Matx33d r = rotation_of(board_to_camera);
  view.all_visible = true;
  for (const cv::Point3d& p : corners) {
    const cv::Vec3d q = r * cv::Vec3d(p.x, p.y, p.z) + board_to_camera.tvec;
    if (q[2] <= 0) view.all_visible = false;
  }
  for (const cv::Point2d& p : project_points(camera, board_to_camera, corners)) {
    view.image_points.emplace_back(static_cast<float>(p.x), static_cast<float>(p.y));
    if (p.x < 0 || p.y < 0 || p.x > camera.image_size.width - 1 || p.y > camera.image_size.height - 1) view.all_visible = false;
  }
  return view;
}

}  // namespace autoseal::scene
