// sealsim's bead model (--bead, --bead-plot, the stats' bead lines): the plant's dispenser
// (host/bead's Dispenser with the config's dispenser.* parameters) fed the valve pin every
// simulated millisecond, what leaves the nozzle deposited where the carriage is (host/bead's
// BeadProfile), and the carriage's speed along it (ToolSpeedProfile). A bead starts with each
// job and takes what flows until the next one starts, so a stop's late flow lands in it; the
// files and the stats show the last job's bead.
#pragma once

#include <optional>
#include <string>

#include "autoseal/bead/bead_profile.h"
#include "autoseal/bead/dispenser.h"
#include "autoseal/bead/tool_speed.h"
#include "autoseal/core/motion.h"

namespace autoseal::sim {

class BeadRecorder {
 public:
  // `bead_mm_s`: the path speed an even bead is laid at (the nominal volume per mm is the
  // dispenser's flow over it).
  BeadRecorder(const bead::DispenserParams& dispenser, double bead_mm_s);

  void job_started(double t_s, bead::BeadPoint carriage);
  // The job's first code's start and each code's target, lattice steps: a closed path ends at
  // its start.
  void code_done(core::LatticePoint start, core::LatticePoint target);
  void job_ended();
  // Every simulated millisecond: the time, the valve pin and the carriage.
  void sample(double t_s, bool valve_open, bead::BeadPoint carriage);

  bool any_job() const { return bead_.started(); }
  bead::BeadFigures figures() const;
  // The stats' lines ("  bead: ..."); empty before a job.
  std::string stats_text() const;
  // Throw std::runtime_error naming the file when it cannot be written. Before any job the CSV
  // has its header only, and write_plot writes nothing and returns false.
  void write_csv(const std::string& path) const;
  bool write_plot(const std::string& path) const;

 private:
  bead::Dispenser dispenser_;
  double nominal_mm3_per_mm_;
  double bead_mm_s_;
  bead::BeadProfile bead_;
  bead::ToolSpeedProfile tool_speed_;
  std::optional<core::LatticePoint> start_;
  core::LatticePoint last_target_{0, 0};
};

}  // namespace autoseal::sim
