#include "autoseal/registration/machine_placement.h"

#include <cmath>
#include <sstream>

#include "autoseal/atomic_write.h"

namespace autoseal::registration {

namespace {

constexpr double kMinSpanMm = 50.0;

[[noreturn]] void refuse(const std::string& message) { throw PlacementError(message); }

[[noreturn]] void bad_key(const std::filesystem::path& path, const std::string& key, const std::string& expected) {
  refuse(path.string() + ": key '" + key + "': " + expected);
}

}  // namespace

MachinePlacement fit_field_to_machine(const std::vector<TaughtPoint>& points) {
  if (points.size() < 2) refuse("the fit needs at least 2 marker centres, " + std::to_string(points.size()) + " taught");
  cv::Point2d pc(0, 0), qc(0, 0);
  for (const TaughtPoint& p : points) {
    pc += p.field_mm;
    qc += p.machine_mm;
  }
  pc *= 1.0 / static_cast<double>(points.size());
  qc *= 1.0 / static_cast<double>(points.size());
  double dot = 0, cross = 0, spread = 0;
  double span = 0;
  for (const TaughtPoint& p : points) {
    const cv::Point2d a = p.field_mm - pc, b = p.machine_mm - qc;
    dot += a.x * b.x + a.y * b.y;
    cross += a.x * b.y - a.y * b.x;
    spread += a.dot(a);
    for (const TaughtPoint& o : points) span = std::max(span, cv::norm(p.field_mm - o.field_mm));
  }
  if (span < kMinSpanMm) refuse("the taught marker centres are less than 50 mm apart: teach markers at opposite corners");
  const double angle = std::atan2(cross, dot);
  MachinePlacement placement;
  placement.points = points;
  placement.rotation_deg = angle * 180.0 / CV_PI;
  placement.scale = std::hypot(dot, cross) / spread;
  const double c = std::cos(angle), s = std::sin(angle);
  const cv::Point2d t(qc.x - (c * pc.x - s * pc.y), qc.y - (s * pc.x + c * pc.y));
  placement.field_to_machine = cv::Matx23d(c, -s, t.x, s, c, t.y);
  double sum = 0;
  for (const TaughtPoint& p : points) {
    const double r = cv::norm(placement.to_machine(p.field_mm) - p.machine_mm);
    placement.residuals_mm.push_back(r);
    placement.max_residual_mm = std::max(placement.max_residual_mm, r);
    sum += r * r;
  }
  placement.rms_mm = std::sqrt(sum / static_cast<double>(points.size()));
  if (std::abs(placement.scale - 1.0) > kMaxTeachScaleError) {
    std::ostringstream message;
    message.precision(4);
    message << "the taught distances are " << placement.scale
            << " times the mat's (1 +- 0.01 allowed): the mat is printed at the wrong scale, or a marker was taught "
               "at the wrong place";
    refuse(message.str());
  }
  if (placement.max_residual_mm > kMaxTeachResidualMm) {
    std::ostringstream message;
    message.precision(3);
    for (size_t i = 0; i < points.size(); ++i) {
      if (placement.residuals_mm[i] == placement.max_residual_mm) {
        message << "marker " << points[i].marker_id << " is " << placement.residuals_mm[i]
                << " mm off the fit (at most 0.5 mm): re-teach it with the nozzle over its centre";
      }
    }
    refuse(message.str());
  }
  return placement;
}

void write_machine_file(const std::filesystem::path& path, const MachinePlacement& placement) {
  cv::FileStorage fs(".yml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY);
  fs.writeComment("autoseal machine.yml: where the field mat lies on the machine (sealcal teach)");
  fs << "field_to_machine" << cv::Mat(placement.field_to_machine);
  fs << "rotation_deg" << placement.rotation_deg;
  fs << "scale" << placement.scale;
  fs << "rms_residual_mm" << placement.rms_mm;
  fs << "max_residual_mm" << placement.max_residual_mm;
  fs << "points" << "[";
  for (size_t i = 0; i < placement.points.size(); ++i) {
    const TaughtPoint& p = placement.points[i];
    fs << "{" << "marker" << p.marker_id << "field_mm" << cv::Vec2d(p.field_mm.x, p.field_mm.y) << "machine_mm"
       << cv::Vec2d(p.machine_mm.x, p.machine_mm.y) << "residual_mm"
       << (i < placement.residuals_mm.size() ? placement.residuals_mm[i] : 0.0) << "}";
  }
  fs << "]";
  write_file_atomically(path, fs.releaseAndGetString());
}

MachinePlacement read_machine_file(const std::filesystem::path& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) refuse(path.string() + ": no such file (make it with sealcal teach)");
  cv::FileStorage fs;
  try {
    fs.open(path.string(), cv::FileStorage::READ);
  } catch (const cv::Exception&) {
    refuse(path.string() + ": not an OpenCV FileStorage (YAML or XML) file");
  }
  if (!fs.isOpened()) refuse(path.string() + ": not an OpenCV FileStorage (YAML or XML) file");
  const cv::FileNode node = fs["field_to_machine"];
  if (node.empty()) bad_key(path, "field_to_machine", "missing (a 2 x 3 matrix)");
  cv::Mat m;
  try {
    node >> m;
  } catch (const cv::Exception&) {
    bad_key(path, "field_to_machine", "not a matrix");
  }
  if (m.rows != 2 || m.cols != 3 || m.channels() != 1) bad_key(path, "field_to_machine", "expected a 2 x 3 matrix");
  m.convertTo(m, CV_64F);
  MachinePlacement placement;
  for (int r = 0; r < 2; ++r) {
    for (int c = 0; c < 3; ++c) {
      const double v = m.at<double>(r, c);
      if (!std::isfinite(v)) bad_key(path, "field_to_machine", "a number is not finite");
      placement.field_to_machine(r, c) = v;
    }
  }
  const cv::Matx23d& f = placement.field_to_machine;
  const double det = f(0, 0) * f(1, 1) - f(0, 1) * f(1, 0);
  const double orth = f(0, 0) * f(0, 1) + f(1, 0) * f(1, 1);
  if (std::abs(det - 1.0) > 1e-6 || std::abs(orth) > 1e-6) {
    bad_key(path, "field_to_machine", "its left 2 x 2 part must be a rotation (scale 1, no mirror)");
  }
  placement.rotation_deg = std::atan2(f(1, 0), f(0, 0)) * 180.0 / CV_PI;
  const auto number = [&](const char* key, double& out) {
    const cv::FileNode n = fs[key];
    if (n.empty()) return;
    if (!n.isReal() && !n.isInt()) bad_key(path, key, "expected a number");
    out = static_cast<double>(n);
  };
  number("scale", placement.scale);
  number("rms_residual_mm", placement.rms_mm);
  number("max_residual_mm", placement.max_residual_mm);
  return placement;
}

}  // namespace autoseal::registration
