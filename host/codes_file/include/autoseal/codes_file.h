// The CODES.txt file: `# key: value` header lines, then one direction code per line (sealpath writes
// it, sealsend reads it). The reader also accepts the bare form: digits 0..8 separated by whitespace
// or commas, without a header.
#ifndef AUTOSEAL_CODES_FILE_H
#define AUTOSEAL_CODES_FILE_H

#include <cstddef>
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "autoseal/direction_code.h"

namespace autoseal {

inline constexpr std::string_view kCodesFileFormat = "autoseal-codes 1";

// A point given as two numbers, e.g. `start_mm: 17.5 -87.5` (field frame: X right, Y up, mm).
struct PointXY {
  double x = 0.0;
  double y = 0.0;
  friend bool operator==(const PointXY&, const PointXY&) = default;
};

enum class PathDirection { kClockwise, kCounterClockwise };

// "cw" / "ccw".
std::string_view to_string(PathDirection direction);

// The frame the codes' lattice is anchored in (`frame:`): the field's (field mode, or registration
// without the mat's place on the machine) or the machine's (registration with machine.yml: the
// lattice anchored at machine zero, and start_machine_mm is then required).
enum class PathFrame { kField, kMachine };

// "field" / "machine".
std::string_view to_string(PathFrame frame);

struct CodesFile {
  // Header fields; all empty when the file was in the bare form. `format` is "autoseal-codes 1".
  std::optional<std::string> format;
  std::optional<std::string> source;
  std::optional<double> mm_per_px;
  std::optional<double> step_mm;
  std::optional<PointXY> start_px;
  std::optional<PointXY> start_mm;
  // Where the path starts in machine coordinates (mm from machine zero, `start_machine_mm: X Y`):
  // sealsend travels there before the job.
  std::optional<PointXY> start_machine_mm;
  std::optional<PathDirection> direction;
  std::optional<std::size_t> count;  // as read; the writer always writes codes.size()
  std::optional<double> length_mm;
  // Registration (sealpath --camera): the frame, how the photo was tied to the table
  // (`registration: mat-aruco`), the part's height and the fits' RMS errors in pixels.
  std::optional<PathFrame> frame;
  std::optional<std::string> registration;
  std::optional<double> part_height_mm;
  std::optional<double> camera_rms_px;
  std::optional<double> fiducial_rms_px;
  // `# key: value` lines with keys this version does not know, in file order (kept, not interpreted).
  std::vector<std::pair<std::string, std::string>> other_header;
  std::vector<DirectionCode> codes;
};

// A file that cannot be read or is not a valid codes file. line() and column() are 1-based, 0 when
// the problem is not at one place (e.g. the file cannot be opened). what() is "file:line:column: ...".
class CodesFileError : public std::runtime_error {
 public:
  CodesFileError(std::string file, std::size_t line, std::size_t column, const std::string& problem);
  const std::string& file() const noexcept { return file_; }
  std::size_t line() const noexcept { return line_; }
  std::size_t column() const noexcept { return column_; }
  const std::string& problem() const noexcept { return problem_; }

 private:
  std::string file_;
  std::size_t line_;
  std::size_t column_;
  std::string problem_;
};

// Parses the text of a codes file; `file_name` is only used in error messages. Throws CodesFileError
// for a bad code or header value, a header `count` that disagrees with the codes, `frame: machine`
// without `start_machine_mm`, or no codes at all.
CodesFile parse_codes_file(std::string_view text, std::string_view file_name);

// Reads and parses `path`; throws CodesFileError (also when the file cannot be opened or read).
CodesFile read_codes_file(const std::filesystem::path& path);
// The same, and hands back in *bytes the file's bytes as read (sealsend's job log hashes them).
CodesFile read_codes_file(const std::filesystem::path& path, std::string* bytes);

// The text write_codes_file writes: header lines for the fields that are set (format always, count
// always = codes.size()), then one code per line. Throws std::invalid_argument when `file.count` is
// set and differs from codes.size(), or when there are no codes.
std::string format_codes_file(const CodesFile& file);

// Writes format_codes_file(file) atomically (temporary file + rename): on failure the old `path`, if
// any, is left untouched and no partial file remains. Throws OutputFileError (atomic_write.h) or
// std::invalid_argument.
void write_codes_file(const std::filesystem::path& path, const CodesFile& file);

// Sum of the step lengths: step_mm per straight code, step_mm * sqrt(2) per diagonal one.
double path_length_mm(const std::vector<DirectionCode>& codes, double step_mm);

}  // namespace autoseal

#endif  // AUTOSEAL_CODES_FILE_H
