// The bead as a picture (sealsim --bead-plot): the carriage's path coloured by the volume per mm
// it got (over nominal, with a scale bar), axes in mm, the start and, on a closed path, the
// closure marked, every gap bin (under half nominal) and blob bin (over one and a half) ringed,
// and the bead's figures in the title.
#pragma once

#include <string>

#include "autoseal/bead/bead_profile.h"

namespace autoseal::bead {

// Throws std::runtime_error naming the file when it cannot be written (or nothing was laid).
void write_bead_plot(const BeadProfile& bead, const BeadFigures& figures, const std::string& path);

}  // namespace autoseal::bead
