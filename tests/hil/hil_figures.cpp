// hil_figures: the firmware's figures for CI, measured on the real image in simavr while it runs
// the paper's closed 1016-code path on the default plant with its travel on (500 mm in Y), homed
// and at the path's start first: control-loop pass cycles (last, max), main-loop pass and the
// rest of a pass after the control period (max), missed ticks, encoder ISR cycles (max), CPU load
// with both axes at no-load speed, and RAM: static data and the deepest stack (the free RAM is
// painted before boot; its first overwritten byte marks the deepest the stack went), and the
// tool's speed along the bead (host/bead's ToolSpeedProfile over the plant's carriage and the
// image's valve pin, every simulated millisecond). Not a test:
// it prints, and exits non-zero only if the job did not run. --profile adds where the longest
// control pass spent its own cycles and where the longest rest of a pass spent its cycles, by
// function (the simulation runs about three times slower).
//
//   hil_figures [sealfw.elf] [--profile]      (default: the image this build made)
#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <string>
#include <vector>

#include "autoseal/bead/tool_speed.h"
#include "autoseal/sim/avr_machine.h"
#include "autoseal/sim/reference_paths.h"
#include "hil_job.h"

int main(int argc, char** argv) {
  using namespace autoseal::sim;
  std::string elf = SEALFW_ELF;
  bool profile = false;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--profile") {
      profile = true;
    } else if (!arg.empty() && arg[0] != '-') {
      elf = arg;
    } else {
      std::fprintf(stderr, "hil_figures: unknown option %s (usage: hil_figures [sealfw.elf] [--profile])\n",
                   arg.c_str());
      return 2;
    }
  }
  try {
    const PlantParams plant = hil::job_plant();
    hil::AvrLine line = hil::make_line(elf);
    AvrMachine& m = line.machine();
    m.paint_stack();
    if (profile) m.profile_longest_pass();
    const auto codes = closed_contour(1016);
    // Homed and at its start first (through the sender's machine session), as every job.
    const hil::JobStart js = hil::prepare_job(line, codes, hil::start_inside(codes));
    if (!js.ok) {
      std::fprintf(stderr, "hil_figures: %s\n", js.message.c_str());
      return 1;
    }
    const auto wall_start = std::chrono::steady_clock::now();
    autoseal::bead::ToolSpeedProfile tool_speed;
    const auto carriage = [&m] {
      return autoseal::bead::BeadPoint{m.plant().position_mm(Axis::kX), m.plant().position_mm(Axis::kY)};
    };
    tool_speed.start(0.0, carriage());  // each_ms counts from the job's start
    const hil::JobRun run = hil::run_job(line, codes, js, 400'000, 300, [&](uint64_t ms) {
      tool_speed.sample(static_cast<double>(ms) / 1000.0, carriage(), m.valve_open());
    });
    const autoseal::bead::ToolSpeedFigures tool = tool_speed.figures();
    const double wall_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
    const double sim_s = static_cast<double>(run.sim_ms) / 1000.0;
    const FirmwareCost cost = m.cost();
    const RamUse ram = m.ram_use();
    constexpr double kCpuHz = 16e6;
    // No-load speed at the encoder: both axes, every edge an interrupt (x4 decoding).
    const double edges_per_s_axis =
        plant.motor.no_load_rpm / 60.0 * plant.x.counts_per_rev;
    const double edges_per_s = edges_per_s_axis * 2;
    const double isr_share = edges_per_s * cost.encoder_isr_cycles_max / kCpuHz;
    // The control pass's own work: the ISRs that hit it are counted in their own term.
    const double loop_share = 1000.0 * cost.loop_cycles_own_max / kCpuHz;
    std::printf("== firmware figures (%s in simavr, 16 MHz; closed 1016-code path, default plant, 500 mm Y travel)\n",
                elf.c_str());
    std::printf("job:                %s, %zu codes in %.1f s simulated (%.1f s wall, %.1fx real time)\n",
                run.done ? "completed" : "NOT COMPLETED", run.executed.size(), sim_s,
                wall_s, wall_s > 0 ? sim_s / wall_s : 0.0);
    std::printf("control loop pass:  last %u cycles, max %u cycles (a period is 16000)%s\n",
                cost.loop_cycles_last, cost.loop_cycles_max,
                cost.loop_cycles_max > 16000 ? "  <- over one period" : "");
    std::printf("  its own work:     max %u cycles (without the interrupts that hit the pass)\n",
                cost.loop_cycles_own_max);
    std::printf("main-loop pass:     max %u cycles (a control period, or a protocol step)\n",
                cost.pass_cycles_max);
    std::printf("rest of a pass:     max %u cycles (from a control pass's return to the next "
                "one's entry: protocol steps, LED, watchdog)\n",
                cost.after_pass_cycles_max);
    std::printf("missed ticks:       %u\n", cost.missed_ticks);
    std::printf("encoder ISR:        max %u cycles (entry to RETI), %llu interrupts\n",
                cost.encoder_isr_cycles_max, static_cast<unsigned long long>(cost.encoder_isr_count));
    std::printf("CPU load at max motor speed: %.1f %% = encoder %.0f edges/s x %u cycles (%.1f %%) "
                "+ control loop 1000/s x %u cycles (%.1f %%), over 16e6 (worst case: both axes at "
                "no-load speed %.0f rpm, %d counts/rev)\n",
                100.0 * (isr_share + loop_share), edges_per_s, cost.encoder_isr_cycles_max,
                100.0 * isr_share, cost.loop_cycles_own_max, 100.0 * loop_share, plant.motor.no_load_rpm,
                plant.x.counts_per_rev);
    std::printf("RAM:                static %u bytes, deepest stack %u bytes, never touched %u bytes "
                "(of 8192)\n",
                ram.static_bytes, ram.stack_max_bytes, ram.free_bytes);
    std::printf("tool speed:         CV %.1f %% over %zu windows of %.0f mm of the carriage's path with "
                "the valve open (%.0f mm left out at each end); mean %.2f, min %.2f, max %.2f mm/s\n",
                100.0 * tool.cv, tool.windows, autoseal::bead::ToolSpeedProfile::kWindowMm,
                autoseal::bead::ToolSpeedProfile::kTrimMm, tool.mean_mm_s, tool.min_mm_s, tool.max_mm_s);
    if (profile) {
      std::printf("longest control pass (%u cycles of its own), by function:\n", cost.loop_cycles_own_max);
      for (const FunctionCycles& f : m.longest_pass_by_function()) {
        std::printf("  %6u  %s\n", f.cycles, f.function.c_str());
      }
      std::printf("longest rest of a pass (%u cycles, interrupts included), by function:\n",
                  cost.after_pass_cycles_max);
      for (const FunctionCycles& f : m.longest_rest_by_function()) {
        std::printf("  %6u  %s\n", f.cycles, f.function.c_str());
      }
    }
    return run.done ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "hil_figures: %s\n", e.what());
    return 2;
  }
}
