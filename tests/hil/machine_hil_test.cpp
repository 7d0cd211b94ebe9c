// Machine coordinates on the real image in simavr, with the plant's travel, hard stops and
// switches on: homing from two power-up positions (one on a switch) ends homed with machine zero
// at the same place; a limit switch pressed mid-job cuts the motors within one control period and
// latches FAULT(LIMIT) naming it, clears homed and refuses START until homed again; the operator
// buttons pause, resume and abort a job; the nozzle is down only in the job.
//
// These need the controller core's homing, limit and button logic (firmware/core, issue 10's
// controller part). On a core without homing (a HOME gets NAK(UNKNOWN_TYPE)) they skip.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "autoseal/core/board.h"
#include "autoseal/core/controller_config.h"
#include "autoseal/sim/avr_machine.h"
#include "hil_link.h"

namespace autoseal::sim {
namespace {

constexpr uint64_t kControlPeriodCycles = 16000;  // 1 ms at 16 MHz
constexpr const char* kNoHoming = "the image's core has no homing yet (firmware/core's part of issue 10)";

double counts_per_mm() {
  const core::ControllerConfig c{};
  return c.counts_per_step() * 1000.0 / c.step_um;
}

PlantParams plant_at(double x_mm, double y_mm) {
  PlantParams p;
  p.limits = true;
  p.x.start_mm = x_mm;
  p.y.start_mm = y_mm;
  return p;
}

// Where machine zero is in the plant's table mm, per axis, after homing: the table position now
// minus the machine position the image reports.
struct Zero {
  double x_mm;
  double y_mm;
};

Zero home_from(double x_mm, double y_mm, uint64_t seed) {
  PlantParams p = plant_at(x_mm, y_mm);
  p.seed = seed;
  AvrMachine m(SEALFW_ELF, p, 115200);
  hil::RawLink link(m);
  link.heartbeats = true;
  link.pump(30);
  const size_t from = link.statuses.size();
  if (!hil::core_has_homing(link)) return {NAN, NAN};
  bool nozzle_down_while_homing = false;
  bool valve_open_while_homing = false;
  EXPECT_TRUE(link.pump_until(
      [&] {
        nozzle_down_while_homing = nozzle_down_while_homing || m.nozzle_down();
        valve_open_while_homing = valve_open_while_homing || m.valve_open();
        return hil::motion_ended(link, from, ControllerState::kHoming);
      },
      120'000))
      << "homing from (" << x_mm << ", " << y_mm << ") mm did not end";
  EXPECT_FALSE(nozzle_down_while_homing) << "the nozzle is up while homing";
  EXPECT_FALSE(valve_open_while_homing) << "the valve is closed while homing";
  link.pump(300);  // at rest
  const std::optional<StatusMsg> st = link.status();
  EXPECT_TRUE(st.has_value());
  if (!st) return {NAN, NAN};
  EXPECT_EQ(st->state, ControllerState::kIdle) << "from (" << x_mm << ", " << y_mm << ") mm";
  EXPECT_NE(st->flags & kFlagHomed, 0u) << "from (" << x_mm << ", " << y_mm << ") mm";
  EXPECT_EQ(st->fault, FaultCode::kNone) << fault_description(st->fault, st->internal_fault,
                                                              st->fault_detail);
  const int32_t tolerance = core::ControllerConfig{}.tolerance_counts;
  EXPECT_LE(std::abs(st->machine_x_counts), tolerance) << "at machine zero after homing";
  EXPECT_LE(std::abs(st->machine_y_counts), tolerance) << "at machine zero after homing";
  EXPECT_EQ(st->inputs & 0x0F, 0u) << "no switch pressed at machine zero";
  EXPECT_EQ(m.drive_x(), 0);
  EXPECT_EQ(m.drive_y(), 0);
  return {m.plant().position_mm(Axis::kX) - st->machine_x_counts / counts_per_mm(),
          m.plant().position_mm(Axis::kY) - st->machine_y_counts / counts_per_mm()};
}

TEST(HilMachine, HomesFromTwoPowerUpPositions) {
  // One with the carriage on the X-min switch (it backs off first) and beyond the Y-max switch
  // (homing Y moves away from it), one in the travel.
  const Zero a = home_from(-3.0, 403.0, 1);
  if (std::isnan(a.x_mm)) GTEST_SKIP() << kNoHoming;
  const Zero b = home_from(60.0, 35.0, 2);
  std::printf("machine zero at table (%.4f, %.4f) mm and (%.4f, %.4f) mm\n", a.x_mm, a.y_mm,
              b.x_mm, b.y_mm);
  // The plant's min switches trip at -2 mm, the pull-off is 2 mm: machine zero is table 0.
  EXPECT_NEAR(a.x_mm, 0.0, 0.05);
  EXPECT_NEAR(a.y_mm, 0.0, 0.05);
  EXPECT_NEAR(b.x_mm, a.x_mm, 0.02) << "machine zero repeats";
  EXPECT_NEAR(b.y_mm, a.y_mm, 0.02) << "machine zero repeats";
}

TEST(HilMachine, LimitPressedMidJobCutsTheMotorsAndFaultsNamingIt) {
  AvrMachine m(SEALFW_ELF, plant_at(30.0, 30.0), 115200);
  hil::RawLink link(m);
  std::vector<core::CodeDone> done;
  m.set_code_done([&](const core::CodeDone& d) { done.push_back(d); });
  link.pump(30);
  int32_t sx = 0, sy = 0;
  bool has_homing = false;
  ASSERT_TRUE(hil::prepare_job_here(link, &sx, &sy, &has_homing));
  if (!has_homing) GTEST_SKIP() << kNoHoming;
  done.clear();
  const std::vector<DirectionCode> codes(40, DirectionCode::kNorthEast);
  ASSERT_TRUE(hil::start_codes(link, codes, sx, sy));
  ASSERT_TRUE(link.pump_until([&] { return done.size() >= 6; }, 10'000));
  m.advance_cycles(5000);
  ASSERT_NE(m.drive_x(), 0);
  ASSERT_NE(m.drive_y(), 0);
  // The X-max switch opens (its wire breaks): both motors off within one control period.
  m.plant().set_switch_fault(LimitSwitch::kXMax, SwitchFault::kBrokenWire);
  const uint64_t pressed = m.cycles();
  while ((m.drive_x() != 0 || m.drive_y() != 0) && m.cycles() - pressed < 10 * kControlPeriodCycles) {
    m.advance_cycles(50);
  }
  const uint64_t latency = m.cycles() - pressed;
  std::printf("X-max mid-job: both outputs off after %llu cycles\n",
              static_cast<unsigned long long>(latency));
  EXPECT_LE(latency, kControlPeriodCycles);
  const size_t from = link.statuses.size();
  ASSERT_TRUE(link.pump_until(
      [&] {
        for (size_t i = from; i < link.statuses.size(); ++i) {
          if (link.statuses[i].state == ControllerState::kFault) return true;
        }
        return false;
      },
      50));
  for (int i = 0; i < 100; ++i) {
    link.step();
    ASSERT_EQ(m.drive_x(), 0);
    ASSERT_EQ(m.drive_y(), 0);
  }
  std::optional<StatusMsg> st = link.status();
  ASSERT_TRUE(st.has_value());
  EXPECT_EQ(st->state, ControllerState::kFault);
  EXPECT_EQ(st->fault, FaultCode::kLimit);
  EXPECT_EQ(st->fault_detail, static_cast<uint8_t>(LimitSwitchId::kXMax))
      << fault_description(st->fault, st->internal_fault, st->fault_detail);
  EXPECT_EQ(st->flags & kFlagHomed, 0u) << "a hard limit clears homed";
  EXPECT_NE(st->inputs & limit_switch_bit(LimitSwitchId::kXMax), 0u);
  EXPECT_FALSE(m.nozzle_down());
  EXPECT_FALSE(m.valve_open());
  // CLEAR_FAULT works with the switch still pressed; START is then refused until homed again.
  const uint8_t clear = link.send(ClearFaultMsg{});
  link.pump_until([&] { return link.answered(clear); }, 100);
  EXPECT_TRUE(link.acked(clear));
  const uint8_t start = link.send(StartMsg{0, 1, sx, sy});
  link.pump_until([&] { return link.answered(start); }, 100);
  const std::optional<NakMsg> nak = link.nak_of(start);
  ASSERT_TRUE(nak.has_value()) << "START after a hard limit must be refused";
  EXPECT_EQ(nak->reason, NakReason::kNotHomed);
}

// Presses `buttons` for `ms` milliseconds, then releases them.
void press(hil::RawLink& link, uint8_t buttons, uint32_t ms) {
  link.m.set_buttons(buttons);
  link.pump(ms);
  link.m.set_buttons(0);
}

bool saw_state(const hil::RawLink& link, size_t from, ControllerState state) {
  for (size_t i = from; i < link.statuses.size(); ++i) {
    if (link.statuses[i].state == state) return true;
  }
  return false;
}

TEST(HilMachine, OperatorButtonsPauseResumeAndAbortAJob) {
  AvrMachine m(SEALFW_ELF, plant_at(30.0, 30.0), 115200);
  hil::RawLink link(m);
  std::vector<core::CodeDone> done;
  m.set_code_done([&](const core::CodeDone& d) { done.push_back(d); });
  link.pump(30);
  int32_t sx = 0, sy = 0;
  bool has_homing = false;
  ASSERT_TRUE(hil::prepare_job_here(link, &sx, &sy, &has_homing));
  if (!has_homing) GTEST_SKIP() << kNoHoming;
  EXPECT_FALSE(m.nozzle_down()) << "up before the job";
  done.clear();
  const std::vector<DirectionCode> codes(48, DirectionCode::kEast);
  ASSERT_TRUE(hil::start_codes(link, codes, sx, sy));
  ASSERT_TRUE(link.pump_until([&] { return done.size() >= 4; }, 10'000));
  EXPECT_TRUE(m.nozzle_down()) << "down on the bead";

  // Feed hold: held longer than the debounce, the job stops and holds for the operator.
  size_t from = link.statuses.size();
  m.set_buttons(core::kButtonFeedHold);
  link.pump(40);
  std::optional<StatusMsg> st = link.status();
  ASSERT_TRUE(st.has_value());
  EXPECT_NE(st->inputs & kInputFeedHold, 0u) << "STATUS shows the button held";
  m.set_buttons(0);
  ASSERT_TRUE(link.pump_until([&] { return saw_state(link, from, ControllerState::kHold); }, 3000))
      << "feed hold brings the job to HOLD";
  link.pump(200);
  st = link.status();
  ASSERT_TRUE(st.has_value());
  EXPECT_EQ(st->state, ControllerState::kHold);
  EXPECT_EQ(st->hold_reason, HoldReason::kOperator);
  EXPECT_EQ(st->inputs & kInputFeedHold, 0u) << "released";
  const size_t held_at = done.size();
  link.pump(300);
  EXPECT_EQ(done.size(), held_at) << "no code completes while holding";
  EXPECT_TRUE(m.nozzle_down()) << "a hold keeps the nozzle down";

  // Cycle start: running again, codes complete.
  from = link.statuses.size();
  press(link, core::kButtonCycleStart, 40);
  ASSERT_TRUE(link.pump_until([&] { return saw_state(link, from, ControllerState::kRunning); }, 500));
  ASSERT_TRUE(link.pump_until([&] { return done.size() >= held_at + 3; }, 5000)) << "the job goes on";

  // Abort: motors off at once, IDLE, the job ended by the operator, nozzle up.
  from = link.statuses.size();
  press(link, core::kButtonAbort, 40);
  ASSERT_TRUE(link.pump_until([&] { return saw_state(link, from, ControllerState::kIdle); }, 500));
  link.pump(20);
  EXPECT_EQ(m.drive_x(), 0);
  EXPECT_EQ(m.drive_y(), 0);
  EXPECT_FALSE(m.valve_open());
  st = link.status();
  ASSERT_TRUE(st.has_value());
  EXPECT_EQ(st->state, ControllerState::kIdle);
  EXPECT_EQ(st->job_end, JobEnd::kOperatorAbort);
  link.pump(static_cast<uint32_t>(core::ControllerConfig{}.nozzle_settle_ms) + 50);
  EXPECT_FALSE(m.nozzle_down()) << "up after the job";
  EXPECT_LT(done.size(), codes.size()) << "the abort ended the job early";
}

TEST(HilMachine, ShortButtonBlipsAreDebouncedAway) {
  AvrMachine m(SEALFW_ELF, plant_at(30.0, 30.0), 115200);
  hil::RawLink link(m);
  std::vector<core::CodeDone> done;
  m.set_code_done([&](const core::CodeDone& d) { done.push_back(d); });
  link.pump(30);
  int32_t sx = 0, sy = 0;
  bool has_homing = false;
  ASSERT_TRUE(hil::prepare_job_here(link, &sx, &sy, &has_homing));
  if (!has_homing) GTEST_SKIP() << kNoHoming;
  done.clear();
  const std::vector<DirectionCode> codes(24, DirectionCode::kEast);
  ASSERT_TRUE(hil::start_codes(link, codes, sx, sy));
  ASSERT_TRUE(link.pump_until([&] { return done.size() >= 2; }, 10'000));
  // 5 ms blips, far shorter than the 20 ms debounce: noise on the cable, not a press.
  const size_t from = link.statuses.size();
  for (int i = 0; i < 5; ++i) {
    press(link, core::kButtonAbort, 5);
    link.pump(10);
    press(link, core::kButtonFeedHold, 5);
    link.pump(10);
  }
  EXPECT_FALSE(saw_state(link, from, ControllerState::kIdle));
  EXPECT_FALSE(saw_state(link, from, ControllerState::kStopping));
  const std::optional<StatusMsg> st = link.status();
  ASSERT_TRUE(st.has_value());
  EXPECT_EQ(st->state, ControllerState::kRunning);
}

}  // namespace
}  // namespace autoseal::sim
