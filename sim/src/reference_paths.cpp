#include "autoseal/sim/reference_paths.h"

#include <stdexcept>

namespace autoseal::sim {

DirectionCode opposite(DirectionCode code) {
  if (code == DirectionCode::kStop) return code;
  return direction_code_from_value(static_cast<uint8_t>((to_value(code) + 3) % 8 + 1));
}

std::vector<DirectionCode> closed_contour(size_t codes) {
  if (codes == 0 || codes % 8 != 0) throw std::invalid_argument("closed_contour: codes % 8 != 0");
  using D = DirectionCode;
  // Four sides clockwise from the top; the other four are their mirror images, so it closes.
  const std::vector<std::vector<D>> patterns = {
      {D::kEast, D::kEast, D::kSouthEast},
      {D::kSouthEast, D::kSouth},
      {D::kSouth, D::kSouth, D::kSouth, D::kSouthWest},
      {D::kSouthWest, D::kWest},
  };
  const size_t side = codes / 8;
  std::vector<DirectionCode> out;
  out.reserve(codes);
  for (int half = 0; half < 2; ++half) {
    for (const auto& pattern : patterns) {
      for (size_t i = 0; i < side; ++i) {
        const D code = pattern[i % pattern.size()];
        out.push_back(half == 0 ? code : opposite(code));
      }
    }
  }
  return out;
}

std::vector<StepPoint> lattice_points(const std::vector<DirectionCode>& codes) {
  std::vector<StepPoint> points{{0, 0}};
  for (const DirectionCode code : codes) {
    const StepDelta d = delta_of(code);
    points.push_back({points.back().x + d.dx, points.back().y + d.dy});
  }
  return points;
}

}  // namespace autoseal::sim
