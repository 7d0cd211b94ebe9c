// Reference code sequences for tests and the benchmark.
#pragma once

#include <cstddef>
#include <vector>

#include "autoseal/direction_code.h"

namespace autoseal::sim {

// The code for the opposite move (E <-> W, NE <-> SW, ...); kStop stays kStop.
DirectionCode opposite(DirectionCode code);

// A closed, clockwise, 8-connected contour of exactly `codes` moves (a multiple of 8): eight
// sides, each mixing a straight and a diagonal direction like a traced part outline, so it has
// junctions of every kind. The paper's part has 1016.
std::vector<DirectionCode> closed_contour(size_t codes = 1016);

// Lattice points visited by `codes`, starting at (0, 0): size codes.size() + 1.
struct StepPoint {
  int x;
  int y;
};
std::vector<StepPoint> lattice_points(const std::vector<DirectionCode>& codes);

}  // namespace autoseal::sim
