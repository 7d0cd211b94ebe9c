// The bead a job laid, along the carriage's actual path: the volume that left the nozzle, binned
// by the carriage's arc length since the job started (bins of kBinMm), and the figures a plant
// checks a gasket bead by: its evenness against the nominal volume per mm, the bins under half or
// over one and a half times nominal (gaps and blobs), and, on a closed path, how the bead's end
// meets its start.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

namespace autoseal::bead {

struct BeadPoint {
  double x_mm = 0;
  double y_mm = 0;
};

struct BeadBin {
  double s_mm = 0;          // arc length at the bin's start
  double volume_mm3 = 0;
  BeadPoint at;             // where the carriage first was in this bin
};

struct BeadFigures {
  bool any = false;                 // a bead was laid (some volume deposited)
  double nominal_mm3_per_mm = 0;    // flow / bead speed
  double length_mm = 0;             // of the path, from the job's start to its end
  double cv = 0;                    // of the volume per mm over the path's bins
  double min_ratio = 0, max_ratio = 0;  // volume per mm over nominal, lowest and highest bin
  size_t blobs = 0;                 // bins over kBlobRatio times nominal
  size_t gaps = 0;                  // bins under kGapRatio times nominal
  bool closed = false;              // the path ends where it began
  double closure_gap_mm = 0;        // closed: length under kGapRatio where the end meets the start
  double closure_excess_mm = 0;     // closed: length over kBlobRatio there
  double closure_max_ratio = 0;     // closed: the highest bin there
  double after_end_mm3 = 0;         // what left the nozzle after the carriage stopped for good
};

class BeadProfile {
 public:
  static constexpr double kBinMm = 0.5;
  static constexpr double kGapRatio = 0.5, kBlobRatio = 1.5;
  static constexpr double kClosureMm = 10.0;  // either side of the start, on a closed path

  // A new bead: the job starts with the carriage at (x, y).
  void start(BeadPoint at);
  // The carriage is at `at` now and `volume_mm3` left the nozzle since the last call.
  void deposit(BeadPoint at, double volume_mm3);
  // The job's path ended (the carriage is where it stops); what is deposited after this counts
  // in after_end_mm3 and in the last bin, where it lands.
  void end_path();
  bool started() const { return started_; }
  bool path_ended() const { return ended_; }

  const std::vector<BeadBin>& bins() const { return bins_; }
  double length_mm() const { return s_mm_; }
  // Bin i's length along the path: kBinMm, but the last one's as far as the path went (at least
  // a micrometre, so that what it holds has a volume per mm).
  double bin_length_mm(size_t i) const;
  // Each bin's volume per mm over `nominal_mm3_per_mm`.
  std::vector<double> ratios(double nominal_mm3_per_mm) const;
  // `nominal`: the volume per mm of an even bead (flow over the bead speed); `closed`: the path
  // ends at its start, so its first and last bins are neighbours.
  BeadFigures figures(double nominal_mm3_per_mm, bool closed) const;
  // s_mm, volume_mm3_per_mm, ratio (over nominal), x_mm, y_mm: one row a bin. Throws
  // std::runtime_error naming the file when it cannot be written.
  void write_csv(const std::string& path, double nominal_mm3_per_mm) const;

 private:
  bool started_ = false;
  bool ended_ = false;
  BeadPoint last_;
  double s_mm_ = 0;
  double after_end_mm3_ = 0;
  std::vector<BeadBin> bins_;
};

}  // namespace autoseal::bead
