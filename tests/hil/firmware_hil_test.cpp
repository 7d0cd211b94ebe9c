// The image in simavr at the AvrMachine level, where time is counted in CPU cycles, with the real
// sender library (StreamSession) as its host in simulated time: the paper's closed 1016-code path
// ends back at its start with no control period missed, and the e-stop pin turns both motor
// outputs off within one control period (16 000 cycles at 16 MHz and 1 kHz).
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "autoseal/core/controller_config.h"
#include "autoseal/sim/avr_machine.h"
#include "autoseal/sim/reference_paths.h"
#include "hil_job.h"

namespace autoseal::sim {
namespace {

constexpr uint64_t kControlPeriodCycles = 16000;  // 1 ms at 16 MHz

TEST(HilFirmware, ClosedPathOf1016CodesEndsAtItsStart) {
  hil::AvrLine line = hil::make_line(SEALFW_ELF);
  AvrMachine& m = line.machine();
  const auto codes = closed_contour(1016);
  // Homed, then at a start that keeps the 437.5 x 450 mm contour 10 mm inside the 500 x 500 mm
  // travel.
  const hil::JobStart js = hil::prepare_job(line, codes, hil::start_inside(codes));
  ASSERT_TRUE(js.ok) << js.message;
  const int32_t start_x = js.start_count_x();
  const int32_t start_y = js.start_count_y();
  // The host core needs 64 s for this path; 300 s of simulated time is a generous bound.
  const hil::JobRun run = hil::run_job(line, codes, js, 300'000, 500);
  ASSERT_TRUE(run.done) << "job not completed in " << run.sim_ms << " ms simulated, "
                        << run.executed.size() << " codes executed: " << run.outcome.message;
  const auto points = lattice_points(codes);
  ASSERT_EQ(run.executed.size(), codes.size());
  for (size_t i = 0; i < codes.size(); ++i) {
    ASSERT_EQ(run.executed[i].index, i);
    ASSERT_EQ(run.executed[i].code, codes[i]) << "index " << i;
    ASSERT_EQ(run.executed[i].target.x, js.start.x + points[i + 1].x) << "index " << i;
    ASSERT_EQ(run.executed[i].target.y, js.start.y + points[i + 1].y) << "index " << i;
  }
  // Back at the start point (in the image's machine frame) within the completion tolerance of
  // the image's controller: 24 counts (1920 counts per 5 mm turn: 0.0625 mm) on each axis, after
  // 500 ms at rest.
  const int32_t tolerance = core::ControllerConfig{}.tolerance_counts;
  EXPECT_LE(std::abs(m.plant().encoder_count(Axis::kX) - start_x), tolerance);
  EXPECT_LE(std::abs(m.plant().encoder_count(Axis::kY) - start_y), tolerance);
  EXPECT_EQ(m.drive_x(), 0);
  EXPECT_EQ(m.drive_y(), 0);
  // Every control period ran: the image counts a tick that came while the last was still due
  // (simavr counts cycles, so this is the same on every run).
  EXPECT_EQ(m.cost().missed_ticks, 0u);
  std::printf("closed path: %zu codes in %.1f s simulated, ends %d, %d counts from its start "
              "(the image measured %d, %d at the last code)\n",
              run.executed.size(), static_cast<double>(run.sim_ms) / 1000.0,
              m.plant().encoder_count(Axis::kX) - start_x,
              m.plant().encoder_count(Axis::kY) - start_y, run.executed.back().measured_x,
              run.executed.back().measured_y);
}

// Streams diagonal codes (both motors driven) until `codes_before` have run, then presses the
// e-stop `offset` cycles into a millisecond and returns the cycles until both outputs were off.
uint64_t estop_latency(uint64_t offset, uint32_t codes_before) {
  hil::AvrLine line = hil::make_line(SEALFW_ELF);
  AvrMachine& m = line.machine();
  std::vector<DirectionCode> codes(200, DirectionCode::kNorthEast);
  const hil::JobStart js = hil::prepare_job(line, codes, hil::start_inside(codes));
  EXPECT_TRUE(js.ok) << js.message;
  if (!js.ok) return 0;
  sender::testing::RecordingObserver observer;
  sender::StreamSession session(
      sender::Job{codes, 0, core::ControllerConfig{}.step_um / 1000.0, js.start.x, js.start.y},
      hil::job_options(js), line, observer);
  while (line.executed.size() < codes_before && m.elapsed_ms() < 20'000 && !session.finished()) {
    line.step(session);
  }
  EXPECT_GE(line.executed.size(), codes_before)
      << "the job did not get going: " << session.outcome().message;
  m.advance_cycles(offset);
  EXPECT_NE(m.drive_x(), 0) << "X must be driven when the e-stop is pressed";
  EXPECT_NE(m.drive_y(), 0) << "Y must be driven when the e-stop is pressed";
  m.set_estop(true);
  const uint64_t pressed = m.cycles();
  while ((m.drive_x() != 0 || m.drive_y() != 0) && m.cycles() - pressed < 10 * kControlPeriodCycles) {
    m.advance_cycles(50);
  }
  const uint64_t latency = m.cycles() - pressed;
  // And they stay off (FAULT latched), the host still connected and listening.
  for (int i = 0; i < 50; ++i) {
    line.step(session);
    EXPECT_EQ(m.drive_x(), 0);
    EXPECT_EQ(m.drive_y(), 0);
  }
  EXPECT_TRUE(session.last_status().has_value() &&
              session.last_status()->state == ControllerState::kFault &&
              session.last_status()->fault == FaultCode::kEmergencyStop)
      << "the image reports FAULT EMERGENCY_STOP";
  EXPECT_EQ(session.outcome().code, sender::ExitCode::kControllerFault)
      << session.outcome().message;
  EXPECT_EQ(session.outcome().fault, FaultCode::kEmergencyStop) << session.outcome().message;
  return latency;
}

TEST(HilFirmware, EstopTurnsBothMotorOutputsOffWithinOneControlPeriod) {
  // Pressed at several phases of the 1 ms control period, mid-job, both axes moving.
  uint64_t worst = 0;
  const uint64_t offsets[] = {0, 3000, 8000, 12500, 15900};
  for (size_t i = 0; i < std::size(offsets); ++i) {
    const uint64_t latency = estop_latency(offsets[i], 20 + static_cast<uint32_t>(i));
    std::printf("e-stop pressed %llu cycles into a step: both outputs off after %llu cycles\n",
                static_cast<unsigned long long>(offsets[i]), static_cast<unsigned long long>(latency));
    worst = std::max(worst, latency);
  }
  EXPECT_LE(worst, kControlPeriodCycles) << "worst e-stop latency " << worst << " cycles";
}

}  // namespace
}  // namespace autoseal::sim
