// The flashed image in simavr: it boots with the motors off and says HELLO, runs codes on the
// plant one lattice step each (homed first, from where it powered up), stops the motors within
// one control period of the e-stop, and a hung main loop is ended by the AVR watchdog with a new
// session.
#include "autoseal/sim/avr_machine.h"

#include <gtest/gtest.h>

#include <cmath>
#include <optional>
#include <vector>

#include "autoseal/frame.h"
#include "autoseal/messages.h"
#include "hil_link.h"

namespace autoseal::sim {
namespace {

struct Link {
  explicit Link(AvrMachine& machine) : m(machine) {}
  AvrMachine& m;
  FrameDecoder decoder;
  uint8_t seq = 0;
  std::vector<HelloMsg> hellos;
  std::vector<AckMsg> acks;
  std::vector<NakMsg> naks;
  std::vector<StatusMsg> statuses;

  template <typename M>
  void send(const M& msg) {
    uint8_t wire[kMaxWireFrameSize];
    const size_t n = encode_message(msg, seq++, wire, sizeof wire);
    ASSERT_GT(n, 0u);
    m.host_write(wire, n);
  }
  void pump(uint32_t ms) {
    for (uint32_t i = 0; i < ms; ++i) {
      m.step();
      for (uint8_t b : m.host_read()) {
        if (decoder.push(b) != FrameStatus::kFrame) continue;
        HelloMsg h;
        AckMsg a;
        NakMsg n;
        StatusMsg s;
        if (decode_message(decoder, &h) == DecodeResult::kOk) hellos.push_back(h);
        if (decode_message(decoder, &a) == DecodeResult::kOk) acks.push_back(a);
        if (decode_message(decoder, &n) == DecodeResult::kOk) naks.push_back(n);
        if (decode_message(decoder, &s) == DecodeResult::kOk) statuses.push_back(s);
      }
    }
  }
};

PlantParams plant() { return PlantParams{}; }

TEST(Hil, BootsWithMotorsOffAndSaysHello) {
  AvrMachine m(SEALFW_ELF, plant(), 115200);
  Link link(m);
  link.pump(50);
  ASSERT_EQ(link.hellos.size(), 1u);
  EXPECT_EQ(link.hellos[0].protocol_version, kProtocolVersion);
  EXPECT_EQ(link.hellos[0].counts_per_step, 480);
  EXPECT_EQ(link.hellos[0].step_um, 1250);
  EXPECT_NE(link.hellos[0].session_id, 0u);
  EXPECT_EQ(m.drive_x(), 0);
  EXPECT_EQ(m.drive_y(), 0);
  EXPECT_FALSE(m.valve_open());
}

TEST(Hil, EachCodeMovesThePlantOneStep) {
  // Travel, switches and hard stops on (homing needs them); the carriage powers up 50 mm inside
  // both axes (on the 1.25 mm lattice), where the job starts once homed.
  PlantParams p = plant();
  p.limits = true;
  p.x.start_mm = 50.0;
  p.y.start_mm = 50.0;
  AvrMachine m(SEALFW_ELF, p, 115200);
  hil::RawLink link(m);
  std::vector<core::CodeDone> done;
  m.set_code_done([&](const core::CodeDone& d) { done.push_back(d); });
  link.pump(20);
  // HOME, then MOVE_TO back to the power-up point; START there.
  int32_t sx = 0, sy = 0;
  ASSERT_TRUE(hil::prepare_job_here(link, &sx, &sy));
  const std::optional<StatusMsg> at_start = link.status();
  ASSERT_TRUE(at_start.has_value());
  // The plant's encoder where the image's machine point is (constant once homed).
  const int32_t offset_x = m.plant().encoder_count(Axis::kX) - at_start->machine_x_counts;
  const int32_t offset_y = m.plant().encoder_count(Axis::kY) - at_start->machine_y_counts;
  const std::vector<int> codes = {4, 4, 3, 2, 1, 8, 7, 6, 5, 4};
  std::vector<DirectionCode> path;
  for (int v : codes) path.push_back(direction_code_from_value(static_cast<uint8_t>(v)));
  ASSERT_TRUE(hil::start_codes(link, path, sx, sy));
  link.pump_until([&] { return done.size() >= codes.size(); }, 4000);
  ASSERT_EQ(done.size(), codes.size());
  int x = sx, y = sy;
  for (size_t i = 0; i < codes.size(); ++i) {
    const StepDelta d = delta_of(direction_code_from_value(static_cast<uint8_t>(codes[i])));
    x += d.dx;
    y += d.dy;
    EXPECT_EQ(done[i].index, i);
    EXPECT_EQ(done[i].target.x, x);
    EXPECT_EQ(done[i].target.y, y);
  }
  link.pump(300);
  // Net move of this path: +2 steps in X, 0 in Y from its start; 480 counts a step. The last
  // code completes within the controller's 24-count tolerance; the motors then go off and the
  // carriage may coast a little further, so a tenth of a step (48 counts, 0.125 mm) is the bound
  // here.
  EXPECT_NEAR(m.plant().encoder_count(Axis::kX), (sx + 2) * 480 + offset_x, 48);
  EXPECT_NEAR(m.plant().encoder_count(Axis::kY), sy * 480 + offset_y, 48);
  EXPECT_EQ(m.drive_x(), 0);
  EXPECT_EQ(m.drive_y(), 0);
  const FirmwareCost cost = m.cost();
  EXPECT_GT(cost.loop_cycles_max, 0u);
  EXPECT_LT(cost.loop_cycles_max, 16000u) << "a control period must fit in its 1 ms";
  // A pass may run past one period while it answers a frame, but never so long that a tick is
  // lost: the tick flag holds one pending period.
  EXPECT_LT(cost.pass_cycles_max, 2 * 16000u);
  EXPECT_EQ(cost.missed_ticks, 0u);
  EXPECT_GT(cost.encoder_isr_count, 0u);
  std::printf("control period: last %u, max %u cycles; longest pass %u; encoder ISR max %u cycles (%llu ISRs)\n",
              cost.loop_cycles_last, cost.loop_cycles_max, cost.pass_cycles_max, cost.encoder_isr_cycles_max,
              static_cast<unsigned long long>(cost.encoder_isr_count));
}

TEST(Hil, TheLongestControlPassIsProfiledByTheImagesFunctions) {
  AvrMachine m(SEALFW_ELF, plant(), 115200);
  m.profile_longest_pass();
  Link link(m);
  link.pump(50);
  const std::vector<FunctionCycles> by_function = m.longest_pass_by_function();
  ASSERT_FALSE(by_function.empty());
  uint64_t total = 0;
  bool pass_named = false;
  bool core_named = false;
  for (const FunctionCycles& f : by_function) {
    total += f.cycles;
    pass_named = pass_named || f.function == "sealfw_control_pass";
    core_named = core_named || f.function.rfind("autoseal::core::", 0) == 0;  // demangled
  }
  EXPECT_TRUE(pass_named);
  EXPECT_TRUE(core_named);
  // Every own cycle of that pass is in some function's share, nothing twice; the ISRs that hit
  // it are not (the interrupt response of a few cycles each aside).
  const uint32_t own = m.cost().loop_cycles_own_max;
  EXPECT_NEAR(static_cast<double>(total), own, 0.02 * own + 16) << own;
  for (size_t i = 1; i < by_function.size(); ++i) {
    EXPECT_GE(by_function[i - 1].cycles, by_function[i].cycles) << "the most cycles first";
  }
}

TEST(Hil, WatchdogEndsAHungLoopWithANewSession) {
  AvrMachine m(SEALFW_ELF, plant(), 115200);
  Link link(m);
  link.pump(20);
  ASSERT_EQ(link.hellos.size(), 1u);
  m.hang_main_loop();
  link.pump(200);
  ASSERT_EQ(link.hellos.size(), 2u) << "the watchdog should have reset the MCU";
  EXPECT_NE(link.hellos[1].session_id, link.hellos[0].session_id);
  EXPECT_EQ(link.hellos[1].reset_cause, ResetCause::kWatchdog);
  EXPECT_EQ(link.hellos[1].previous_session_id, link.hellos[0].session_id)
      << "the reset carry survives a watchdog reset";
  EXPECT_EQ(link.hellos[0].previous_session_id, 0u) << "nothing is carried from power-on";
  EXPECT_EQ(m.boots(), 2u);
}

}  // namespace
}  // namespace autoseal::sim
