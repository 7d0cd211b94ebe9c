// `sealcal teach --port P -o machine.yml [--markers 0,1,2,3] [--home]`: where the field mat lies on
// the machine. The user jogs the nozzle (sealsend's jog, the same keys) over the centre of each
// marker asked for and presses Enter; u forgets the last one, f fits early (after two), q leaves
// without writing. The rigid fit (machine_placement.h) is printed (rotation, translation, scale,
// each marker's residual) and written to machine.yml atomically; a fit it refuses writes nothing.
// The machine must be homed (the taught positions are from machine zero): without --home an
// unhomed machine is refused, with --home it is homed first.
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include "autoseal/atomic_write.h"
#include "autoseal/registration/field_mat.h"
#include "autoseal/registration/machine_placement.h"
#include "autoseal/sender/text_format.h"
#include "commands.h"
#include "jog_terminal.h"
#include "machine_commands.h"
#include "machine_open.h"

namespace autoseal::sealcal {

namespace {

using registration::FieldMat;
using registration::TaughtPoint;
using sender::format;
using sender::MachineOp;

struct TeachOptions {
  std::string port;
  uint32_t baud = 115200;
  std::string output;
  std::string markers = "0,1,2,3";
  bool home = false;
  bool verbose = false;
};

// "0,1,2,3" -> the ids, in the order they are taught; empty with *problem set when malformed.
std::vector<int> parse_markers(const std::string& text, std::string* problem) {
  std::vector<int> ids;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    if (item.size() != 1 || item[0] < '0' || item[0] >= '0' + FieldMat::kMarkerCount) {
      *problem = "--markers: expected marker ids 0 to 3 separated by commas (e.g. 0,1,2,3), found '" + text + "'";
      return {};
    }
    const int id = item[0] - '0';
    for (const int seen : ids) {
      if (seen == id) {
        *problem = "--markers: marker " + std::to_string(id) + " is named twice in '" + text + "'";
        return {};
      }
    }
    ids.push_back(id);
  }
  if (ids.size() < 2) {
    *problem = "--markers: at least two markers are needed for the fit (three or four give residuals), found '" +
               text + "'";
    return {};
  }
  return ids;
}

cv::Point2d marker_centre(int id) {
  return {FieldMat::kMarkerCentre[static_cast<size_t>(id)][0], FieldMat::kMarkerCentre[static_cast<size_t>(id)][1]};
}

std::string ask_text(int id) {
  const cv::Point2d c = marker_centre(id);
  return format("jog the nozzle over the centre of marker %d (field %g, %g mm) and press Enter", id, c.x, c.y);
}

bool homed(const sealsend::MachineRun& r) { return r.status && (r.status->flags & kFlagHomed) != 0; }

int teach_on(sealsend::Machine& machine, const TeachOptions& o, const std::vector<int>& markers) {
  sealsend::Reporter& out = machine.reporter();
  const auto machine_error = [&](const sealsend::MachineRun& r, const char* doing) {
    out.error(std::string(doing) + ": " + r.outcome.message + "; nothing written to " + o.output);
    return r.outcome.code == sender::ExitCode::kAborted ? kAborted : kMachine;
  };
  sealsend::MachineRun r = machine.run_ops({});
  if (r.outcome.code != sender::ExitCode::kDone || !r.status || !r.hello) return machine_error(r, "connecting");
  if (!homed(r)) {
    if (!o.home) {
      out.error("the machine is not homed: its positions count from where it powered up, so a taught "
                "placement would not hold after the next homing. Home it first (`sealsend --port " +
                o.port + " home`) or give --home; nothing written to " + o.output);
      return kMachine;
    }
    out.info("homing (--home)");
    r = machine.run_ops({MachineOp::home(), MachineOp::status()});
    if (r.outcome.code != sender::ExitCode::kDone) return machine_error(r, "homing");
    if (!homed(r)) {
      out.error("the controller still reports not homed after HOME; nothing written to " + o.output);
      return kMachine;
    }
  }

  std::vector<TaughtPoint> points;
  bool fit_asked = false;
  sealsend::JogExtension teach;
  teach.help = "Enter records the marker asked, u undoes the last, f fits (after two)";
  teach.on_start = [&](sender::MachineSession&) { out.info(ask_text(markers[points.size()])); };
  teach.status = [&]() -> std::string {
    if (points.size() >= markers.size()) return {};
    return format("[%zu/%zu] marker %d next", points.size(), markers.size(), markers[points.size()]);
  };
  teach.on_key = [&](char typed, sender::MachineSession& session, sender::TimePoint) {
    using Action = sealsend::JogExtension::Action;
    if (typed == '\n' || typed == '\r') {
      const auto& s = session.last_status();
      const auto g = session.geometry();
      if (!s || !g || !session.idle() || s->state != ControllerState::kIdle) {
        out.info("the carriage is moving: wait until it stands still, then press Enter");
        return Action::kDone;
      }
      const int id = markers[points.size()];
      TaughtPoint p;
      p.marker_id = id;
      p.field_mm = marker_centre(id);
      p.machine_mm = {g->mm_of_counts(s->machine_x_counts), g->mm_of_counts(s->machine_y_counts)};
      points.push_back(p);
      out.info(format("marker %d recorded at X %.3f mm, Y %.3f mm", id, p.machine_mm.x, p.machine_mm.y));
      if (points.size() == markers.size()) {
        fit_asked = true;
        return Action::kLeave;
      }
      out.info(ask_text(markers[points.size()]) + (points.size() >= 2 ? " (or f to fit now)" : ""));
      return Action::kDone;
    }
    if (typed == 'u') {
      if (points.empty()) {
        out.info("nothing recorded yet: nothing to undo");
        return Action::kDone;
      }
      out.info(format("marker %d forgotten", points.back().marker_id));
      points.pop_back();
      out.info(ask_text(markers[points.size()]));
      return Action::kDone;
    }
    if (typed == 'f') {
      if (points.size() < 2) {
        out.info(format("f fits once two markers are recorded (%zu so far)", points.size()));
        return Action::kDone;
      }
      fit_asked = true;
      return Action::kLeave;
    }
    return Action::kNotMine;
  };
  r = sealsend::run_jog(machine, &teach);
  if (r.outcome.code != sender::ExitCode::kDone) return machine_error(r, "jogging");
  if (!fit_asked) {
    out.error(format("left with q after %zu of %zu markers: nothing fitted, nothing written to %s", points.size(),
                     markers.size(), o.output.c_str()));
    return kAborted;
  }

  std::string report;
  for (const TaughtPoint& p : points) {
    report += format("  marker %d: field %8.3f %8.3f mm  taught at machine %8.3f %8.3f mm\n", p.marker_id,
                     p.field_mm.x, p.field_mm.y, p.machine_mm.x, p.machine_mm.y);
  }
  registration::MachinePlacement placement;
  try {
    placement = registration::fit_field_to_machine(points);
  } catch (const registration::PlacementError& e) {
    out.text(report);
    out.error(std::string("fit refused: ") + e.what() + "; nothing written to " + o.output);
    return kTeachRefused;
  }
  const cv::Matx23d& m = placement.field_to_machine;
  report += format("rotation:    %.4f degrees (field to machine, counter-clockwise)\n", placement.rotation_deg);
  report += format("translation: %.3f %.3f mm (where the field's origin lies on the machine)\n", m(0, 2), m(1, 2));
  report += format("scale:       %.5f (taught distances / the mat's; 1 +- 0.01 accepted, 1 written)\n",
                   placement.scale);
  for (size_t i = 0; i < placement.points.size(); ++i) {
    report += format("residual:    marker %d %.3f mm\n", placement.points[i].marker_id, placement.residuals_mm[i]);
  }
  report += format("rms residual %.3f mm, max %.3f mm (at most 0.5 mm accepted)\n", placement.rms_mm,
                   placement.max_residual_mm);
  try {
    registration::write_machine_file(o.output, placement);
  } catch (const OutputFileError& e) {
    out.text(report);
    out.error(e.what());
    return kCannotWrite;
  }
  out.text(report + "wrote " + o.output + "\n");
  return kOk;
}

int run_teach(const TeachOptions& o) {
  std::string problem;
  const std::vector<int> markers = parse_markers(o.markers, &problem);
  if (markers.empty()) {
    std::fprintf(stderr, "sealcal teach: error: %s\n", problem.c_str());
    return kUsage;
  }
  // Before any jogging: a folder that is not there would lose the user's work at the end.
  const std::filesystem::path parent = std::filesystem::absolute(o.output).parent_path();
  std::error_code ec;
  if (!std::filesystem::is_directory(parent, ec)) {
    std::fprintf(stderr, "sealcal teach: error: cannot write %s: the folder %s does not exist\n", o.output.c_str(),
                 parent.string().c_str());
    return kCannotWrite;
  }
  if (::isatty(STDIN_FILENO) != 1) {
    std::fprintf(stderr,
                 "sealcal teach: error: teach needs a terminal: you jog the nozzle with the arrow keys, read "
                 "from stdin, which is not a terminal here\n");
    return kUsage;
  }
  sealsend::CommonOptions common;
  common.port = o.port;
  common.baud = o.baud;
  common.verbose = o.verbose;
  bool ran = false;
  const int code = sealsend::with_machine(common, [&](sealsend::Machine& machine) {
    ran = true;
    return teach_on(machine, o, markers);
  }, "sealcal");
  return ran ? code : kMachine;  // the port did not open (said why)
}

}  // namespace

void add_teach_command(CLI::App& app, Command& run) {
  auto o = std::make_shared<TeachOptions>();
  CLI::App* teach = app.add_subcommand(
      "teach",
      "Teach where the field mat lies on the machine: jog the nozzle over the markers' centres "
      "(arrows or h/j/k/l, 1/2/3 steps of 0.1/1/10 mm, c continuous, space stops), Enter at each, "
      "u undoes, f fits after two, q leaves; writes machine.yml (needs a terminal and a homed machine)");
  teach->add_option("--port,-p", o->port, "Serial port of the controller (as sealsend's), or auto")->required();
  teach->add_option("--baud,-b", o->baud, "Line rate, raw 8N1")->capture_default_str()->check(CLI::Range(1200u, 4000000u));
  teach->add_option("-o,--output", o->output, "machine.yml to write (field_to_machine and the fit's residuals)")
      ->required();
  teach->add_option("--markers", o->markers, "The markers to teach, in order (at least two)")->capture_default_str();
  teach->add_flag("--home", o->home, "Home the machine first when it is not homed (else an unhomed machine is refused)");
  teach->add_flag("-v,--verbose", o->verbose, "Hex-dump every frame sent and received on stderr");
  teach->footer(
      "Exit codes: 0 written; 2 usage (bad option, no terminal); 5 the controller: the port, no answer, a "
      "fault, a lost link, not homed; 7 machine.yml cannot be written; 10 the fit refused (a residual over "
      "0.5 mm, the scale off 1 by more than 1 %, markers too close): nothing written; 130 left with q "
      "or Ctrl-C (the motors stopped).");
  teach->callback([o, &run]() { run = [o]() { return run_teach(*o); }; });
}

}  // namespace autoseal::sealcal
