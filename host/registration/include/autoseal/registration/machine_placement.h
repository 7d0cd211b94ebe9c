// Where the field mat lies on the machine: the field frame -> machine frame transform (mm -> mm, a
// rotation and a translation) that `sealcal teach` fits from marker centres the user jogged the
// nozzle over, kept in machine.yml (OpenCV FileStorage: `field_to_machine`, a 2 x 3 matrix, and the
// residuals of its fit).
#ifndef AUTOSEAL_REGISTRATION_MACHINE_PLACEMENT_H
#define AUTOSEAL_REGISTRATION_MACHINE_PLACEMENT_H

#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace autoseal::registration {

// The limits of a fit sealcal teach accepts (issue 11).
constexpr double kMaxTeachResidualMm = 0.5;
constexpr double kMaxTeachScaleError = 0.01;

struct TaughtPoint {
  int marker_id = -1;         // the mat's marker whose centre this is
  cv::Point2d field_mm;       // its centre in the field frame
  cv::Point2d machine_mm;     // where the nozzle was over it
};

struct MachinePlacement {
  cv::Matx23d field_to_machine = cv::Matx23d(1, 0, 0, 0, 1, 0);  // [R | t], machine = R field + t
  std::vector<TaughtPoint> points;                                // what it was fitted to
  std::vector<double> residuals_mm;                               // per point, |fit - taught|
  double rms_mm = 0.0;
  double max_residual_mm = 0.0;
  double scale = 1.0;       // of the best similarity fit: how far the taught distances are from the mat's
  double rotation_deg = 0.0;

  cv::Point2d to_machine(const cv::Point2d& field_mm) const {
    const cv::Matx23d& m = field_to_machine;
    return {m(0, 0) * field_mm.x + m(0, 1) * field_mm.y + m(0, 2), m(1, 0) * field_mm.x + m(1, 1) * field_mm.y + m(1, 2)};
  }
  // The inverse: R^T (machine - t).
  cv::Point2d to_field(const cv::Point2d& machine_mm) const {
    const cv::Matx23d& m = field_to_machine;
    const cv::Point2d d(machine_mm.x - m(0, 2), machine_mm.y - m(1, 2));
    return {m(0, 0) * d.x + m(1, 0) * d.y, m(0, 1) * d.x + m(1, 1) * d.y};
  }
};

// Why a fit or a machine.yml was refused; what() says which point, key or limit.
class PlacementError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The rigid fit (rotation and translation, scale 1) of at least two distinct points. Throws
// PlacementError with fewer than 2 points, with points closer than 50 mm together (the angle is
// then not defined well enough), or when the residuals exceed kMaxTeachResidualMm or the
// similarity scale differs from 1 by more than kMaxTeachScaleError.
MachinePlacement fit_field_to_machine(const std::vector<TaughtPoint>& points);

// machine.yml. Writing is atomic. Reading checks the keys and shapes (a rotation: orthonormal
// within 1e-6, not a mirror) and throws PlacementError naming the file and the key.
void write_machine_file(const std::filesystem::path& path, const MachinePlacement& placement);
MachinePlacement read_machine_file(const std::filesystem::path& path);

}  // namespace autoseal::registration

#endif  // AUTOSEAL_REGISTRATION_MACHINE_PLACEMENT_H
