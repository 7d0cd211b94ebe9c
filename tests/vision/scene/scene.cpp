#include "scene.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace autoseal::scene {

namespace {

constexpr double kPi = std::numbers::pi;

double degrees(cv::Point2d d) { return std::atan2(d.y, d.x) * 180.0 / kPi; }
double wrap180(double a) {
  while (a > 180.0) a -= 360.0;
  while (a <= -180.0) a += 360.0;
  return a;
}
cv::Point2d unit(cv::Point2d d) { return d / std::hypot(d.x, d.y); }

class OutlineBuilder {
 public:
  void line_to(double x, double y) { points_.emplace_back(x, y); }
  // Arc about (cx, cy) from a0 to a1 degrees (a1 < a0 runs clockwise), a point every 0.5 mm.
  void arc(double cx, double cy, double r, double a0, double a1) {
    const double sweep = (a1 - a0) * kPi / 180.0;
    const int n = std::max(4, static_cast<int>(std::ceil(std::abs(sweep) * r / 0.5)));
    for (int i = 0; i <= n; ++i) {
      const double a = a0 * kPi / 180.0 + sweep * i / n;
      points_.emplace_back(cx + r * std::cos(a), cy + r * std::sin(a));
    }
  }
  // Arc about (cx, cy) from a0 degrees through a signed sweep (negative: clockwise).
  void sweep(double cx, double cy, double r, double a0, double sweep_deg) { arc(cx, cy, r, a0, a0 + sweep_deg); }
  // The corner at `c`, reached along `u` and left along `v` (unit vectors), rounded with radius r: the
  // arc tangent to both lines (convex or concave alike); r = 0 keeps the sharp corner.
  void round_corner(cv::Point2d c, cv::Point2d u, cv::Point2d v, double r) {
    const double cross = u.x * v.y - u.y * v.x;
    const double turn = std::atan2(cross, u.dot(v));  // signed, radians; > 0 turns left
    if (r <= 0.0 || std::abs(turn) < 1e-9) {
      points_.push_back(c);
      return;
    }
    const double t = r * std::tan(std::abs(turn) / 2.0);
    const cv::Point2d t1 = c - u * t;
    const cv::Point2d normal = turn > 0 ? cv::Point2d(-u.y, u.x) : cv::Point2d(u.y, -u.x);
    const cv::Point2d centre = t1 + normal * r;
    sweep(centre.x, centre.y, r, degrees(t1 - centre), turn * 180.0 / kPi);
  }
  // A polygon whose vertex i is rounded with radius radii[i] (0: sharp), in the polygon's order.
  void rounded_polygon(const std::vector<cv::Point2d>& vertices, const std::vector<double>& radii) {
    const size_t n = vertices.size();
    for (size_t i = 0; i < n; ++i) {
      const cv::Point2d prev = vertices[(i + n - 1) % n];
      const cv::Point2d next = vertices[(i + 1) % n];
      round_corner(vertices[i], unit(vertices[i] - prev), unit(next - vertices[i]), radii[i]);
    }
  }
  // A bolt ear (a circle of radius r about (cx, ye)) on a horizontal edge at y = ye, bulging to +y
  // (side = 1, the edge run left to right) or -y (side = -1, run right to left), blended into the edge
  // by concave fillets: radius in_r where the outline arrives, out_r where it leaves. Each fillet is
  // tangent to the edge and to the ear's circle (outside it).
  void filleted_ear(double cx, double ye, double r, int side, double in_r, double out_r) {
    const double s = side;
    const cv::Point2d ear(cx, ye);
    const double d_in = std::sqrt((r + in_r) * (r + in_r) - in_r * in_r);
    const double d_out = std::sqrt((r + out_r) * (r + out_r) - out_r * out_r);
    const cv::Point2d f_in(cx - s * d_in, ye + s * in_r);
    const cv::Point2d f_out(cx + s * d_out, ye + s * out_r);
    // In: from the edge (below/above the fillet's centre) round to the ear, the short way.
    const double in_start = -90.0 * s;
    sweep(f_in.x, f_in.y, in_r, in_start, wrap180(degrees(ear - f_in) - in_start));
    // Over the ear, clockwise (for the clockwise outline) from one fillet's contact to the other's.
    const double ear_start = degrees(f_in - ear);
    double ear_sweep = degrees(f_out - ear) - ear_start;
    while (ear_sweep >= 0.0) ear_sweep -= 360.0;
    while (ear_sweep < -360.0) ear_sweep += 360.0;
    sweep(cx, ye, r, ear_start, ear_sweep);
    // Out: from the ear back down (up) to the edge.
    const double out_start = degrees(ear - f_out);
    sweep(f_out.x, f_out.y, out_r, out_start, wrap180(-90.0 * s - out_start));
  }
  std::vector<cv::Point2d> take() { return std::move(points_); }

 private:
  std::vector<cv::Point2d> points_;
};

std::vector<cv::Point2d> local_outline(PartKind kind) {
  OutlineBuilder b;
  switch (kind) {
    case PartKind::kRoundedRectangle:
      b.arc(-100, 60, 20, 180, 90);
      b.arc(100, 60, 20, 90, 0);
      b.arc(100, -60, 20, 0, -90);
      b.arc(-100, -60, 20, -90, -180);
      break;
    case PartKind::kChamferedCover:
      b.line_to(-105, 85);
      b.line_to(20, 85);
      b.line_to(20, 60);
      b.line_to(60, 60);
      b.line_to(60, 85);
      b.line_to(105, 85);
      b.line_to(130, 60);
      b.line_to(130, -60);
      b.line_to(105, -85);
      b.line_to(-105, -85);
      b.line_to(-130, -60);
      b.line_to(-130, 60);
      break;
    case PartKind::kLBracket:
      b.line_to(-120, 90);
      b.line_to(-40, 90);
      b.line_to(-40, -20);
      b.line_to(120, -20);
      b.line_to(120, -90);
      b.line_to(-120, -90);
      break;
    case PartKind::kPlateWithEars:
      b.line_to(-110, 70);
      b.arc(-70, 70, 22, 180, 0);
      b.arc(70, 70, 22, 180, 0);
      b.line_to(110, 70);
      b.line_to(110, -70);
      b.arc(70, -70, 22, 0, -180);
      b.arc(-70, -70, 22, 0, -180);
      b.line_to(-110, -70);
      break;
    case PartKind::kEngineBlock:
      b.line_to(-130, 75);
      b.arc(-95, 75, 16, 180, 0);
      b.line_to(-45, 75);
      b.line_to(-40, 92);
      b.line_to(40, 92);
      b.line_to(45, 75);
      b.arc(95, 75, 16, 180, 0);
      b.line_to(130, 75);
      b.line_to(150, 55);
      b.arc(150, 15, 16, 90, -90);
      b.line_to(150, -40);
      b.line_to(125, -40);
      b.line_to(125, -95);
      b.arc(80, -95, 16, 0, -180);
      b.line_to(30, -95);
      b.line_to(30, -78);
      b.line_to(-20, -78);
      b.line_to(-20, -95);
      b.arc(-90, -95, 16, 0, -180);
      b.line_to(-150, -95);
      b.arc(-150, -30, 16, -90, -270);
      b.line_to(-150, 55);
      break;
    case PartKind::kFilletedEars:
      b.round_corner({-110, 70}, {0, 1}, {1, 0}, 6);
      b.filleted_ear(-70, 70, 22, 1, 2, 3);
      b.filleted_ear(70, 70, 22, 1, 4, 6);
      b.round_corner({110, 70}, {1, 0}, {0, -1}, 4);
      b.round_corner({110, -70}, {0, -1}, {-1, 0}, 8);
      b.filleted_ear(70, -70, 22, -1, 5, 2.5);
      b.filleted_ear(-70, -70, 22, -1, 3, 6);
      b.round_corner({-110, -70}, {-1, 0}, {0, 1}, 5);
      break;
    case PartKind::kFilletedL:
      b.rounded_polygon({{-120, 90}, {-40, 90}, {-40, -20}, {120, -20}, {120, -45}, {90, -45}, {90, -65}, {120, -65},
                         {120, -90}, {-120, -90}},
                        {6, 4, 3, 5, 2, 6, 2, 3, 8, 3});
      break;
  }
  return b.take();
}

struct Feature {
  enum Type { kHole, kBoltHead, kRib, kGroove } type;
  cv::Point2d a;
  cv::Point2d b;
  double size;  // radius or width, mm
};

std::vector<Feature> local_features(PartKind kind) {
  switch (kind) {
    case PartKind::kRoundedRectangle:
      return {{Feature::kHole, {-55, 0}, {}, 22}, {Feature::kHole, {55, 0}, {}, 22},
              {Feature::kBoltHead, {-100, 55}, {}, 7}, {Feature::kBoltHead, {100, -55}, {}, 7},
              {Feature::kRib, {-15, -60}, {-15, 60}, 6}, {Feature::kGroove, {-95, -45}, {95, -45}, 3}};
    case PartKind::kChamferedCover:
      return {{Feature::kHole, {-60, 10}, {}, 25}, {Feature::kBoltHead, {-110, -65}, {}, 7},
              {Feature::kBoltHead, {110, -65}, {}, 7}, {Feature::kRib, {0, -70}, {100, 40}, 6},
              {Feature::kGroove, {-115, 45}, {0, 45}, 3}};
    case PartKind::kLBracket:
    case PartKind::kFilletedL:
      return {{Feature::kHole, {-80, 50}, {}, 15}, {Feature::kHole, {70, -55}, {}, 12},
              {Feature::kBoltHead, {-80, -55}, {}, 8}, {Feature::kRib, {-110, -80}, {-50, -30}, 6},
              {Feature::kGroove, {-80, 80}, {-80, 75}, 3}};
    case PartKind::kPlateWithEars:
    case PartKind::kFilletedEars:
      return {{Feature::kHole, {-70, 78}, {}, 8}, {Feature::kHole, {70, 78}, {}, 8},
              {Feature::kHole, {-70, -78}, {}, 8}, {Feature::kHole, {70, -78}, {}, 8},
              {Feature::kHole, {0, 0}, {}, 30}, {Feature::kRib, {-90, -50}, {-90, 50}, 6},
              {Feature::kRib, {90, -50}, {90, 50}, 6}, {Feature::kGroove, {-40, -50}, {40, -50}, 3}};
    case PartKind::kEngineBlock: {
      std::vector<Feature> f;
      for (const double x : {-84.0, -28.0, 28.0, 84.0}) {
        f.push_back({Feature::kHole, {x, 12}, {}, 23});
        f.push_back({Feature::kBoltHead, {x - 28, 45}, {}, 5});
        f.push_back({Feature::kBoltHead, {x + 28, -21}, {}, 5});
      }
      for (const cv::Point2d ear : {cv::Point2d(-95, 78), cv::Point2d(95, 78), cv::Point2d(153, 15),
                                    cv::Point2d(80, -98), cv::Point2d(-90, -98), cv::Point2d(-153, -30)}) {
        f.push_back({Feature::kHole, ear, {}, 6});
      }
      for (const double x : {-120.0, -60.0, 0.0, 60.0, 100.0}) {
        f.push_back({Feature::kRib, {x, -70}, {x + 8, -32}, 5});
      }
      f.push_back({Feature::kGroove, {-135, 62}, {135, 62}, 2.5});
      f.push_back({Feature::kGroove, {-135, -50}, {112, -50}, 2.5});
      f.push_back({Feature::kRib, {-30, 80}, {30, 80}, 4});
      return f;
    }
  }
  return {};
}

cv::Point2d place(cv::Point2d local, cv::Point2d centre, double rotation_deg, double scale) {
  const double a = rotation_deg * kPi / 180.0;
  const double c = std::cos(a);
  const double s = std::sin(a);
  return {centre.x + scale * (c * local.x - s * local.y), centre.y + scale * (s * local.x + c * local.y)};
}

class Canvas {
 public:
  // Field mm -> fine-raster pixel (supersampling factor `ss`), pixel centres at integers.
  Canvas(cv::Size size, double mm_per_px, int ss) : mm_per_px_(mm_per_px), ss_(ss) {
    (void)size;
  }
  cv::Point2d to_fine(cv::Point2d mm) const {
    const double x = mm.x / mm_per_px_;
    const double y = -mm.y / mm_per_px_;
    return {(x + 0.5) * ss_ - 0.5, (y + 0.5) * ss_ - 0.5};
  }
  cv::Point fixed(cv::Point2d mm) const {
    const cv::Point2d f = to_fine(mm);
    return {static_cast<int>(std::lround(f.x * 256.0)), static_cast<int>(std::lround(f.y * 256.0))};
  }
  double px(double mm) const { return mm / mm_per_px_ * ss_; }

 private:
  double mm_per_px_;
  int ss_;
};

// Exact-coverage fill of a polygon into a CV_32F mask (1 inside, fractional at the edge). cv::fillPoly
// is not an area-coverage rasteriser: without anti-aliasing it takes pixels from round(x0) to round(x1)
// (the polygon grown by half a pixel), and LINE_AA grows it by about 0.7 px. So the polygon is filled
// `kOversample` times finer, strip by strip (bounded memory), and area-averaged down: the residual
// growth is 0.5 / kOversample fine px (0.02 mm at 320x240, 0.006 mm at 4000x3000).
void fill_polygon(cv::Mat& mask, const Canvas& canvas, const std::vector<cv::Point2d>& outline_mm) {
  CV_Assert(mask.type() == CV_32F);
  const int over = mask.cols <= 1600 ? 16 : 8;
  std::vector<cv::Point> polygon;
  polygon.reserve(outline_mm.size());
  double top = std::numeric_limits<double>::infinity();
  double bottom = -top;
  for (const cv::Point2d& p : outline_mm) {
    const cv::Point2d f = canvas.to_fine(p);
    top = std::min(top, f.y);
    bottom = std::max(bottom, f.y);
    // Fine pixel (i, j) covers [i - 0.5, i + 0.5); oversampled pixel centres sit at the centres of
    // its sub-cells: u = (x + 0.5) * over - 0.5.
    polygon.emplace_back(static_cast<int>(std::lround(((f.x + 0.5) * over - 0.5) * 256.0)),
                         static_cast<int>(std::lround(((f.y + 0.5) * over - 0.5) * 256.0)));
  }
  const int first_row = std::max(0, static_cast<int>(std::floor(top)) - 1);
  const int last_row = std::min(mask.rows - 1, static_cast<int>(std::ceil(bottom)) + 1);
  constexpr int kStripRows = 16;
  cv::Mat strip(kStripRows * over, mask.cols * over, CV_8UC1);
  cv::Mat strip_f;
  cv::Mat covered;
  std::vector<cv::Point> shifted;
  for (int row = first_row; row <= last_row; row += kStripRows) {
    const int rows = std::min(kStripRows, last_row - row + 1);
    cv::Mat part = strip.rowRange(0, rows * over);
    part.setTo(0);
    shifted = polygon;
    for (cv::Point& p : shifted) p.y -= row * over * 256;
    cv::fillPoly(part, std::vector<std::vector<cv::Point>>{shifted}, cv::Scalar(1), cv::LINE_8, 8);
    part.convertTo(strip_f, CV_32F);
    cv::resize(strip_f, covered, cv::Size(mask.cols, rows), 0, 0, cv::INTER_AREA);
    cv::Mat target = mask.rowRange(row, row + rows);
    target = cv::max(target, covered);
  }
}

cv::Mat low_frequency_noise(cv::Size size, double cell_px, cv::RNG& rng) {
  const cv::Size coarse(std::max(2, static_cast<int>(size.width / cell_px)), std::max(2, static_cast<int>(size.height / cell_px)));
  cv::Mat noise(coarse, CV_32F);
  rng.fill(noise, cv::RNG::NORMAL, 0.0, 1.0);
  cv::Mat out;
  cv::resize(noise, out, size, 0, 0, cv::INTER_CUBIC);
  return out;
}

}  // namespace

const char* to_string(PartKind kind) {
  switch (kind) {
    case PartKind::kRoundedRectangle: return "rounded_rectangle";
    case PartKind::kChamferedCover: return "chamfered_cover";
    case PartKind::kLBracket: return "l_bracket";
    case PartKind::kPlateWithEars: return "plate_with_ears";
    case PartKind::kEngineBlock: return "engine_block";
    case PartKind::kFilletedEars: return "filleted_ears";
    case PartKind::kFilletedL: return "filleted_l";
  }
  return "?";
}

std::vector<cv::Point2d> part_outline_mm(PartKind kind, cv::Point2d centre_mm, double rotation_deg) {
  std::vector<cv::Point2d> outline = local_outline(kind);
  for (cv::Point2d& p : outline) p = place(p, centre_mm, rotation_deg, 1.0);
  return outline;
}

Scene render_scene(const SceneOptions& o) {
  Scene scene;
  scene.mm_per_px = o.field_width_mm / o.size.width;
  const int ss = o.size.width <= 800 ? 4 : (o.size.width <= 1600 ? 2 : 1);
  const cv::Size fine(o.size.width * ss, o.size.height * ss);
  const Canvas canvas(o.size, scene.mm_per_px, ss);
  cv::RNG rng(o.seed);

  struct Placed {
    std::vector<cv::Point2d> outline;
    cv::Point2d centre;
    double scale;
  };
  std::vector<Placed> parts;
  if (o.second_part) {
    // Two similar parts side by side at 45 % size: the pipeline must refuse to choose.
    parts.push_back({{}, {o.centre_mm.x - 95, o.centre_mm.y}, 0.45});
    parts.push_back({{}, {o.centre_mm.x + 95, o.centre_mm.y + 10}, 0.42});
  } else {
    parts.push_back({{}, o.centre_mm, 1.0});
  }
  for (Placed& part : parts) {
    for (const cv::Point2d& p : local_outline(o.part)) part.outline.push_back(place(p, part.centre, o.rotation_deg, part.scale));
  }
  scene.outline_mm = parts.front().outline;

  cv::Mat alpha = cv::Mat::zeros(fine, CV_32F);
  for (const Placed& part : parts) fill_polygon(alpha, canvas, part.outline);
  cv::Mat image(fine, CV_32F, cv::Scalar(o.background_level));
  // Background: a faint cloth texture.
  image += low_frequency_noise(fine, canvas.px(6.0), rng) * 2.0;
  if (o.shadow) {
    cv::Mat shadow = cv::Mat::zeros(fine, CV_32F);
    for (const Placed& part : parts) {
      std::vector<cv::Point2d> shifted = part.outline;
      for (cv::Point2d& p : shifted) p += cv::Point2d(7.0, -7.0);
      fill_polygon(shadow, canvas, shifted);
    }
    const double sigma = canvas.px(3.0);
    cv::GaussianBlur(shadow, shadow, cv::Size(), sigma, sigma);
    image = image.mul(1.0 - 0.6 * shadow);
  }
  cv::Mat part_surface(fine, CV_32F, cv::Scalar(o.part_level));
  part_surface += low_frequency_noise(fine, canvas.px(8.0), rng) * o.texture;
  part_surface += low_frequency_noise(fine, canvas.px(1.5), rng) * (o.texture * 0.4);
  if (o.inner_features) {
    for (const Placed& part : parts) {
      for (const Feature& f : local_features(o.part)) {
        const cv::Point a = canvas.fixed(place(f.a, part.centre, o.rotation_deg, part.scale));
        const cv::Point b = canvas.fixed(place(f.b, part.centre, o.rotation_deg, part.scale));
        const int size = static_cast<int>(std::lround(canvas.px(f.size * part.scale) * 256.0));
        const int width = std::max(1, static_cast<int>(std::lround(canvas.px(f.size * part.scale))));
        const double level = o.part_level;
        switch (f.type) {
          case Feature::kHole:
            cv::circle(part_surface, a, size + static_cast<int>(canvas.px(2.0) * 256), cv::Scalar(level + 30), cv::FILLED, cv::LINE_AA, 8);
            cv::circle(part_surface, a, size, cv::Scalar(level * 0.25), cv::FILLED, cv::LINE_AA, 8);
            break;
          case Feature::kBoltHead:
            cv::circle(part_surface, a, size + static_cast<int>(canvas.px(1.5) * 256), cv::Scalar(level * 0.45), cv::FILLED, cv::LINE_AA, 8);
            cv::circle(part_surface, a, size, cv::Scalar(std::min(250.0, level + 60)), cv::FILLED, cv::LINE_AA, 8);
            break;
          case Feature::kRib: {
            const cv::Point offset(static_cast<int>(canvas.px(f.size * part.scale * 0.6) * 256), static_cast<int>(canvas.px(f.size * part.scale * 0.6) * 256));
            cv::line(part_surface, a + offset, b + offset, cv::Scalar(level * 0.6), width, cv::LINE_AA, 8);
            cv::line(part_surface, a, b, cv::Scalar(std::min(250.0, level + 45)), width, cv::LINE_AA, 8);
            break;
          }
          case Feature::kGroove:
            cv::line(part_surface, a, b, cv::Scalar(level * 0.45), width, cv::LINE_AA, 8);
            break;
        }
      }
    }
  }
  image = image.mul(1.0 - alpha) + part_surface.mul(alpha);
  if (o.stray_washer) {
    const cv::Point2d at(o.field_width_mm - 28.0, -22.0);
    cv::circle(image, canvas.fixed(at), static_cast<int>(canvas.px(12.0) * 256), cv::Scalar(o.part_level * 0.9), cv::FILLED, cv::LINE_AA, 8);
    cv::circle(image, canvas.fixed(at), static_cast<int>(canvas.px(5.0) * 256), cv::Scalar(o.background_level), cv::FILLED, cv::LINE_AA, 8);
    cv::circle(image, canvas.fixed(cv::Point2d(22.0, -o.field_width_mm * o.size.height / o.size.width + 18.0)),
               static_cast<int>(canvas.px(4.0) * 256), cv::Scalar(o.part_level * 0.8), cv::FILLED, cv::LINE_AA, 8);
  }
  if (o.glare) {
    // A specular spot over the top edge of the part.
    double top = -std::numeric_limits<double>::infinity();
    cv::Point2d at;
    for (const cv::Point2d& p : scene.outline_mm) {
      if (p.y > top) {
        top = p.y;
        at = p;
      }
    }
    cv::Mat spot = cv::Mat::zeros(fine, CV_32F);
    cv::circle(spot, canvas.fixed(at + cv::Point2d(30.0, -4.0)), static_cast<int>(canvas.px(1.0) * 256), cv::Scalar(1.0), cv::FILLED, cv::LINE_AA, 8);
    const double sigma = canvas.px(14.0);
    cv::GaussianBlur(spot, spot, cv::Size(), sigma, sigma);
    double peak = 0.0;
    cv::minMaxLoc(spot, nullptr, &peak);
    if (peak > 0) image += spot * (110.0 / peak);
  }
  // Lighting: falls off from left to right, a little vignetting, overall exposure.
  cv::Mat light(fine, CV_32F);
  for (int y = 0; y < fine.height; ++y) {
    float* row = light.ptr<float>(y);
    const double v = (y - fine.height / 2.0) / fine.height;
    for (int x = 0; x < fine.width; ++x) {
      const double u = (x - fine.width / 2.0) / fine.width;
      row[x] = static_cast<float>(o.light * (1.0 - o.gradient * (static_cast<double>(x) / fine.width)) * (1.0 - 0.25 * (u * u + v * v)));
    }
  }
  image = image.mul(light);
  cv::Mat frame;
  if (ss > 1) {
    cv::resize(image, frame, o.size, 0, 0, cv::INTER_AREA);
  } else {
    frame = image;
  }
  cv::GaussianBlur(frame, frame, cv::Size(), 0.6, 0.6);  // lens
  cv::Mat noise(o.size, CV_32F);
  rng.fill(noise, cv::RNG::NORMAL, 0.0, o.noise_sigma);
  frame += noise;
  cv::Mat grey8;
  frame.convertTo(grey8, CV_8U);
  // A cool metallic tint: the pipeline works in grey, the overlay shows colour.
  cv::Mat channels[3];
  grey8.convertTo(channels[0], CV_8U, 1.06, 0);
  channels[1] = grey8;
  grey8.convertTo(channels[2], CV_8U, 0.94, 0);
  cv::merge(channels, 3, scene.image);
  if (o.jpeg_quality > 0) {
    std::vector<uchar> bytes;
    cv::imencode(".jpg", scene.image, bytes, {cv::IMWRITE_JPEG_QUALITY, o.jpeg_quality});
    scene.image = cv::imdecode(bytes, cv::IMREAD_COLOR);
  }
  return scene;
}

namespace {

double distance_to_segment(cv::Point2d p, cv::Point2d a, cv::Point2d b) {
  const cv::Point2d d = b - a;
  const double length2 = d.dot(d);
  double t = length2 > 0 ? (p - a).dot(d) / length2 : 0.0;
  t = std::clamp(t, 0.0, 1.0);
  const cv::Point2d q = a + d * t;
  return std::hypot(p.x - q.x, p.y - q.y);
}

double directed(const std::vector<cv::Point2d>& from, const std::vector<cv::Point2d>& to) {
  double worst = 0.0;
  const size_t n = from.size();
  for (size_t i = 0; i < n; ++i) {
    const cv::Point2d a = from[i];
    const cv::Point2d b = from[(i + 1) % n];
    const int samples = std::max(1, static_cast<int>(std::ceil(std::hypot(b.x - a.x, b.y - a.y) / 0.05)));
    for (int s = 0; s < samples; ++s) {
      const cv::Point2d p = a + (b - a) * (static_cast<double>(s) / samples);
      double best = std::numeric_limits<double>::infinity();
      for (size_t j = 0; j < to.size() && best > worst; ++j) {
        best = std::min(best, distance_to_segment(p, to[j], to[(j + 1) % to.size()]));
      }
      worst = std::max(worst, best);
    }
  }
  return worst;
}

}  // namespace

double hausdorff_mm(const std::vector<cv::Point2d>& a, const std::vector<cv::Point2d>& b) {
  if (a.empty() || b.empty()) {
    throw std::invalid_argument("hausdorff_mm of an empty polyline");
  }
  return std::max(directed(a, b), directed(b, a));
}

}  // namespace autoseal::scene
