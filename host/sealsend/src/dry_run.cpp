#include "dry_run.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>

#include "autoseal/frame.h"
#include "autoseal/messages.h"
#include "autoseal/sender/text_format.h"
#include "job_prediction.h"

namespace autoseal::sealsend {

namespace {

std::string hex(const uint8_t* data, size_t size) {
  std::string out;
  char byte[4];
  for (size_t i = 0; i < size; ++i) {
    std::snprintf(byte, sizeof byte, i == 0 ? "%02X" : " %02X", data[i]);
    out += byte;
  }
  return out;
}

}  // namespace

int dry_run(const std::string& file_name, const CodesFile& file, const DryRunOptions& options) {
  const auto end = static_cast<uint32_t>(file.codes.size());
  const uint32_t first = options.first_index;

  // The path in lattice steps, from the job's start (first_index) on.
  long x = 0, y = 0, min_x = 0, max_x = 0, min_y = 0, max_y = 0;
  std::array<uint32_t, kDirectionCodeCount> histogram{};
  for (uint32_t i = first; i < end; ++i) {
    const StepDelta d = delta_of(file.codes[i]);
    x += d.dx;
    y += d.dy;
    min_x = std::min(min_x, x);
    max_x = std::max(max_x, x);
    min_y = std::min(min_y, y);
    max_y = std::max(max_y, y);
    ++histogram[to_value(file.codes[i])];
  }
  const double step_mm = file.step_mm.value_or(1.25);
  const std::vector<DirectionCode> job_codes(file.codes.begin() + first, file.codes.end());
  const double length_mm = path_length_mm(job_codes, step_mm);

  // The machine frame with the parameter list's defaults (and the file's step).
  sender::MachineGeometry geometry = sender::MachineGeometry::defaults();
  if (file.step_mm) geometry.step_um = static_cast<uint16_t>(std::lround(*file.step_mm * 1000.0));
  std::optional<sender::LatticeStart> start;
  std::optional<sender::TravelExit> exit;
  sender::LatticePoint first_point{};
  if (options.start) {
    start = sender::round_to_lattice(geometry, *options.start);
    first_point = sender::position_before(file.codes, 0, first, start->steps);
    exit = sender::first_exit_from_travel(geometry, file.codes, 0, start->steps);
  }
  const sender::MachineMm first_mm{geometry.mm_of_steps(first_point.x), geometry.mm_of_steps(first_point.y)};
  std::string travel_problem;
  if (exit) {
    travel_problem =
        exit->at_start
            ? sender::format("%s: the start %s is outside the travel %s (the default settings)",
                             file_name.c_str(), sender::mm_text(exit->target_mm).c_str(),
                             geometry.travel_text().c_str())
            : sender::format("%s: the path leaves the travel %s (the default settings) at code "
                             "index %u, which goes to %s",
                             file_name.c_str(), geometry.travel_text().c_str(), exit->index,
                             sender::mm_text(exit->target_mm).c_str());
  }

  // The frames as they would go out, at the protocol's largest CODES frame (the controller's
  // HELLO may ask for fewer codes per frame).
  uint8_t wire[kMaxWireFrameSize];
  uint8_t seq = 1;
  const size_t start_size =
      encode_message(StartMsg{first, end, first_point.x, first_point.y}, seq++, wire, sizeof wire);
  const std::string start_hex = hex(wire, start_size);
  size_t frames = 0, code_bytes = 0;
  std::string first_frame_hex;
  std::vector<std::string> frame_lines;
  for (uint32_t i = first; i < end;) {
    CodesMsg m{};
    m.first_index = i;
    m.count = 0;
    while (i < end && m.push(file.codes[i])) ++i;
    const size_t n = encode_message(m, seq, wire, sizeof wire);
    if (frames == 0) first_frame_hex = hex(wire, n);
    if (options.verbose) {
      char head[96];
      std::snprintf(head, sizeof head, "CODES seq %u first %u count %u (%zu B): ", seq,
                    m.first_index, m.count, n);
      frame_lines.push_back(head + hex(wire, n));
    }
    ++seq;
    ++frames;
    code_bytes += n;
  }
  const uint32_t count = end - first;
  const JobPrediction predicted = predict_job(job_codes, options.settings, bead::DispenserParams{});
  const bead::BeadFigures& bf = predicted.bead;

  if (options.json) {
    nlohmann::json j = {{"event", "dry_run"},
                        {"file", file_name},
                        {"codes", file.codes.size()},
                        {"first_index", first},
                        {"end_index", end},
                        {"job_codes", count},
                        {"step_mm", file.step_mm ? nlohmann::json(*file.step_mm) : nlohmann::json()},
                        {"length_mm", length_mm},
                        {"net_move_steps", {x, y}},
                        {"extent_steps", {{min_x, min_y}, {max_x, max_y}}},
                        {"histogram", histogram},
                        {"start_frame", start_hex},
                        {"codes_frames", frames},
                        {"codes_frame_bytes", code_bytes},
                        {"bytes_per_code", static_cast<double>(code_bytes) / count}};
    if (options.verbose) j["frames"] = frame_lines;
    j["predicted"] = prediction_json(predicted, options.settings_source);
    j["travel_mm"] = {geometry.travel_x_mm, geometry.travel_y_mm};
    j["start_source"] = options.start_source;
    if (start) {
      j["start_mm"] = {start->mm.x, start->mm.y};
      j["start_rounded"] = start->moved;
      j["first_point_mm"] = {first_mm.x, first_mm.y};
      j["first_point_steps"] = {first_point.x, first_point.y};
    }
    if (exit) {
      j["leaves_travel_at"] = exit->index;
      j["leaves_travel_to_mm"] = {exit->target_mm.x, exit->target_mm.y};
    }
    std::printf("%s\n", j.dump().c_str());
    if (exit) std::fprintf(stderr, "sealsend: error: %s\n", travel_problem.c_str());
    return exit ? 2 : 0;
  }
  std::printf("sealsend: dry run of %s, no port opened\n", file_name.c_str());
  std::printf("  file:        %s%s%s\n", file.format ? file.format->c_str() : "bare form (no header)",
              file.source ? ", source " : "", file.source ? file.source->c_str() : "");
  std::printf("  codes:       %zu in the file; this run sends %u..%u (%u codes)%s\n",
              file.codes.size(), first, end - 1, count, first ? " (--resume-from)" : "");
  if (file.step_mm) {
    std::printf("  step:        %.4g mm per code (checked against the controller's HELLO)\n",
                *file.step_mm);
  } else {
    std::printf("  step:        not in the file; the controller's step is used (1.25 mm assumed here)\n");
  }
  std::printf("  path:        %.1f mm, net move (%+ld, %+ld) steps%s, extent x %ld..%ld, y %ld..%ld steps\n",
              length_mm, x, y, (x == 0 && y == 0) ? " (closed)" : "", min_x, max_x, min_y, max_y);
  std::printf("  travel:      %s (the default settings; the controller's may differ)\n",
              geometry.travel_text().c_str());
  if (start) {
    std::printf("  start:       %s from %s%s\n", sender::mm_text(start->mm).c_str(), options.start_source,
                start->moved ? sender::format(" (rounded to the %.4g mm lattice from %s)",
                                              geometry.step_mm(),
                                              sender::mm_text(start->requested).c_str()).c_str()
                             : "");
    std::printf("  travel move: to %s (where code %u starts), valve closed, nozzle up\n",
                sender::mm_text(first_mm).c_str(), first);
    std::printf("  machine:     x %.3f..%.3f mm, y %.3f..%.3f mm%s\n",
                geometry.mm_of_steps(first_point.x + min_x), geometry.mm_of_steps(first_point.x + max_x),
                geometry.mm_of_steps(first_point.y + min_y), geometry.mm_of_steps(first_point.y + max_y),
                exit ? "  LEAVES THE TRAVEL" : ", inside the travel");
  } else {
    std::printf("  start:       where the carriage is (--here), on the nearest lattice point\n");
  }
  std::printf("  histogram:  ");
  for (uint8_t c = 0; c < kDirectionCodeCount; ++c) {
    std::printf(" %u(%s):%u", c, kDirectionCodeTable[c].compass, histogram[c]);
  }
  std::printf("\n  START:       first %u end %u: %s\n", first, end, start_hex.c_str());
  std::printf("  CODES:       %zu frames of up to %u codes, %zu B on the wire (%.3f B per code), "
              "plus the controller's ACKs\n",
              frames, kMaxCodesPerFrame, code_bytes, static_cast<double>(code_bytes) / count);
  std::printf("  first frame: %s\n", first_frame_hex.c_str());
  std::printf("  predicted:   %.2f s from START to the last code (%s: the nozzle's %u ms, then the "
              "path reference over %.1f mm)\n",
              predicted.time_s, options.settings_source.c_str(), options.settings.nozzle_settle_ms,
              predicted.path_mm);
  if (bf.any) {
    std::printf("  bead:        volume per mm CV %.1f %%, min %.2f, max %.2f of nominal (the flow "
                "at %.1f mm/s); %zu blob and %zu gap bins of 0.5 mm%s\n",
                100 * bf.cv, bf.min_ratio, bf.max_ratio, predicted.bead_mm_s, bf.blobs, bf.gaps,
                bf.closed ? sender::format("; closure: gap %.1f mm, excess %.1f mm", bf.closure_gap_mm,
                                           bf.closure_excess_mm).c_str()
                          : "; open path");
  }
  for (const std::string& line : frame_lines) std::printf("  %s\n", line.c_str());
  if (exit) {
    std::fprintf(stderr, "sealsend: error: %s\n", travel_problem.c_str());
    return 2;
  }
  std::printf("sealsend: the file is valid; nothing was sent\n");
  return 0;
}

}  // namespace autoseal::sealsend
