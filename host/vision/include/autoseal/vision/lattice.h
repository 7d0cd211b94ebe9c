// Stages 6 and 7: resample a closed outline (field mm) onto the robot's step lattice, orient it, pick
// its start, and turn it into direction codes with the settled table (common/direction_code.h).
#ifndef AUTOSEAL_VISION_LATTICE_H
#define AUTOSEAL_VISION_LATTICE_H

#include <vector>

#include <opencv2/core.hpp>

#include "autoseal/codes_file.h"
#include "autoseal/direction_code.h"

namespace autoseal::vision {

// A lattice point (i, j) is the field position (i * step_mm, j * step_mm): X right, Y up.
using LatticePoint = cv::Point;

// Grid-intersection digitisation: every crossing of the outline with a lattice line x = i or y = j
// contributes the nearest lattice point on that line (at most step/2 away from the outline), so
// consecutive points are corners of one lattice cell, i.e. 8-neighbours. Then repeated points are
// dropped and retraced spikes (A B A) removed. The result is a closed ring without its start repeated.
std::vector<LatticePoint> resample_onto_lattice(const std::vector<cv::Point2d>& outline_mm, double step_mm);

// Removes repeats and retraced spikes from a closed ring, in place, until none is left.
void remove_retraced_steps(std::vector<LatticePoint>& ring);

// Twice the signed area of a closed ring (shoelace, Y up): > 0 counter-clockwise.
double signed_area2(const std::vector<LatticePoint>& ring);

// Orients the ring and rotates it to start at the left-most point: for clockwise the lowest of the
// left-most points (so the path goes up the left side first, as the paper's result starts going north),
// for counter-clockwise the highest (so it goes down the left side first).
std::vector<LatticePoint> orient_from_leftmost(std::vector<LatticePoint> ring, PathDirection direction);

// One code per move, including the closing move from the last point back to the first, so the codes
// integrated from the start return to it. Throws std::invalid_argument when two consecutive points
// are not 8-neighbours or are equal (a zero code would be a stop, never part of a path).
std::vector<DirectionCode> codes_for_ring(const std::vector<LatticePoint>& ring);

// The lattice points visited by applying `codes` from `start` (count + 1 points; the last equals the
// start when the path is closed).
std::vector<LatticePoint> integrate_codes(LatticePoint start, const std::vector<DirectionCode>& codes);

}  // namespace autoseal::vision

#endif  // AUTOSEAL_VISION_LATTICE_H
