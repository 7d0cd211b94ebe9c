// G-code for a GRBL dispensing table: a codes file's path (start point + direction codes) as G0/G1
// moves in mm, runs of equal codes merged into one G1, the dispense valve switched by M words.
#ifndef AUTOSEAL_GCODE_H
#define AUTOSEAL_GCODE_H

#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "autoseal/codes_file.h"
#include "autoseal/direction_code.h"

namespace autoseal {

// The feed of the G1 moves (the bead's speed), mm/min: a G-code option is refused outside this range.
inline constexpr double kMinGcodeFeedMmPerMin = 1.0;
inline constexpr double kMaxGcodeFeedMmPerMin = 20000.0;

// An option of the G-code writer that cannot be used; what() names the option and what it expects.
class GcodeOptionError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

// A valve command: one M word with an integer number, then at most one S and one P word with
// non-negative numbers, e.g. "M8", "m7", "M3 S1000", "M3S1000", "M106 S255", "M64 P0". Returns it
// upper case with one space between words. Program-flow codes (M0 M1 M2 M6 M30 M60 M98 M99), other
// letters, signs, comments and empty text are refused: throws GcodeOptionError naming `option`.
std::string parse_valve_command(std::string_view text, std::string_view option);

// The frame the coordinates are in. Today sealpath writes field mm (the codes file's start_mm); with
// registration it is the frame the codes file says (`frame: machine`: mm from machine zero).
enum class GcodeFrame { kField, kMachine };

struct GcodeJob {
  std::string source;                       // the photo's file name, for the header comment
  GcodeFrame frame = GcodeFrame::kField;
  PointXY start_mm;                         // where the path starts, in `frame`
  double step_mm = 1.25;                    // the lattice step of one direction code
  std::optional<PathDirection> direction;   // for the header comment only
  std::vector<DirectionCode> codes;
};

struct GcodeOptions {
  double feed_mm_per_min = 0.0;   // F of the G1 moves; must be set (no default bead speed)
  std::string valve_on = "M8";    // GRBL's flood-coolant output
  std::string valve_off = "M9";
  bool select_xy_plane = true;    // G17 in the modal line
};

// Throws GcodeOptionError for a feed outside [kMinGcodeFeedMmPerMin, kMaxGcodeFeedMmPerMin] (or not
// finite), a valve command parse_valve_command refuses, or valve on and off with the same M word.
void validate_gcode_options(const GcodeOptions& options);

// The job of a codes file in the field frame (start_mm, step_mm, codes, source, direction). Throws
// std::invalid_argument when the file has no start_mm or no step_mm (the bare form).
GcodeJob gcode_job_for(const CodesFile& file);

// The points the G1 moves go to, start first: the start, then the end point of each run of equal
// codes (the points inside a straight run are dropped). Code 0 is no move: it is skipped and does
// not end a run. Point k is start + (cumulative steps) * step_mm, from whole step counts.
std::vector<PointXY> merged_path_points(PointXY start_mm, double step_mm, const std::vector<DirectionCode>& codes);

// A coordinate as G-code writes it: mm with 3 decimals, never "-0.000".
std::string format_gcode_mm(double mm);

// The whole program: header comments (what, from which photo, units, frame, path, valve), the modal
// line `G17 G21 G90 G94`, valve off, `G0` to the start, valve on, one `G1` per merged run (F on the
// first), valve off, `M2`. Z is never moved. Every line is at most 80 characters (GRBL's line
// buffer); comment text is reduced to printable ASCII without ( ) or ;. Throws GcodeOptionError
// for bad options and std::invalid_argument for a step that is not positive or a path without moves.
std::string format_gcode(const GcodeJob& job, const GcodeOptions& options);

}  // namespace autoseal

#endif  // AUTOSEAL_GCODE_H
