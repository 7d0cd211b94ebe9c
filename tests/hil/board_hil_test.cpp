// The board's new inputs and outputs on the real image in simavr (firmware/boards/mega2560 and the
// harness's wiring by pins.h): the four limit switch pins read what the plant's switches say
// (pressed by the carriage's position, a stuck contact or a broken wire; released again) and the
// image reports them in STATUS.inputs; an armed switch that trips while its axis drives toward it
// cuts both motor outputs in the pin-change interrupt, well within one control period, and the
// motors stay off; a switch that trips while the axis moves away cuts nothing; the buttons pull
// their pins low; the nozzle is up at boot. Every job here starts where the carriage stands, via
// hil_link.h's prepare_job_here (HOME and MOVE_TO first once the core has homing).
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <vector>

#include "autoseal/core/board.h"
#include "autoseal/sim/avr_machine.h"
#include "hil_link.h"

namespace autoseal::sim {
namespace {

constexpr uint64_t kControlPeriodCycles = 16000;  // 1 ms at 16 MHz

uint8_t bit(LimitSwitch s) { return static_cast<uint8_t>(1u << static_cast<uint8_t>(s)); }

TEST(HilBoard, LimitSwitchPinsFollowThePlantsFaults) {
  // Limits off: the switches are not fitted and read closed unless a fault opens them.
  AvrMachine m(SEALFW_ELF, PlantParams{}, 115200);
  hil::RawLink link(m);
  link.pump(30);
  ASSERT_EQ(m.limit_pins(), 0u);
  std::optional<StatusMsg> st = link.status();
  ASSERT_TRUE(st.has_value());
  EXPECT_EQ(st->inputs & 0x0F, 0u);
  for (int i = 0; i < kLimitSwitchCount; ++i) {
    const auto s = static_cast<LimitSwitch>(i);
    for (SwitchFault fault : {SwitchFault::kStuckPressed, SwitchFault::kBrokenWire}) {
      m.plant().set_switch_fault(s, fault);
      link.pump(5);  // the plant's bounce settles within 3 ms
      EXPECT_EQ(m.limit_pins(), bit(s)) << switch_name(s) << " fault " << static_cast<int>(fault);
      st = link.status();
      ASSERT_TRUE(st.has_value());
      EXPECT_EQ(st->inputs & 0x0F, bit(s))
          << switch_name(s) << ": STATUS.inputs " << static_cast<int>(st->inputs);
      m.plant().set_switch_fault(s, SwitchFault::kNone);
      link.pump(5);
      EXPECT_EQ(m.limit_pins(), 0u) << switch_name(s) << " released";
    }
  }
  st = link.status();
  ASSERT_TRUE(st.has_value());
  EXPECT_EQ(st->inputs & 0x0F, 0u);
}

TEST(HilBoard, LimitSwitchPinsFollowTheCarriagesPosition) {
  // Powered up beyond the X-min trip point (-2 mm) and the Y-max one (travel + 2 mm), short of
  // the hard stops (6 mm further): both pressed, the other two closed, from the first STATUS.
  PlantParams p;
  p.limits = true;
  p.x.start_mm = -3.0;
  p.y.start_mm = p.y.travel_mm + 3.0;
  AvrMachine m(SEALFW_ELF, p, 115200);
  hil::RawLink link(m);
  link.pump(30);
  const uint8_t expected = static_cast<uint8_t>(bit(LimitSwitch::kXMin) | bit(LimitSwitch::kYMax));
  EXPECT_EQ(m.limit_pins(), expected);
  const std::optional<StatusMsg> st = link.status();
  ASSERT_TRUE(st.has_value());
  EXPECT_EQ(st->inputs & 0x0F, expected);
  EXPECT_EQ(m.drive_x(), 0);
  EXPECT_EQ(m.drive_y(), 0);
}

TEST(HilBoard, LimitSwitchBounceReachesThePin) {
  // The plant's contact chatters for bounce_ms after each change: the pin follows the chatter
  // (the image's interrupt and the core's debounce see what a real switch gives them).
  AvrMachine m(SEALFW_ELF, PlantParams{}, 115200);
  hil::RawLink link(m);
  link.pump(20);
  m.plant().set_switch_fault(LimitSwitch::kYMin, SwitchFault::kStuckPressed);
  int changes = 0;
  uint8_t last = m.limit_pins();
  for (int i = 0; i < 4 * 16000 / 200; ++i) {  // 4 ms in 200-cycle slices
    m.advance_cycles(200);
    const uint8_t now = m.limit_pins();
    if (now != last) ++changes;
    last = now;
  }
  EXPECT_EQ(last, bit(LimitSwitch::kYMin));
  EXPECT_GE(changes, 3) << "open, a bounce closed, open again at least";
  EXPECT_EQ(changes % 2, 1) << "it ends open";
}

TEST(HilBoard, ButtonsPullTheirPinsLow) {
  AvrMachine m(SEALFW_ELF, PlantParams{}, 115200);
  hil::RawLink link(m);
  link.pump(20);
  EXPECT_EQ(m.button_pins_low(), 0u) << "released buttons read high through the pull-ups";
  for (uint8_t b : {core::kButtonCycleStart, core::kButtonFeedHold, core::kButtonAbort,
                    static_cast<uint8_t>(core::kButtonFeedHold | core::kButtonAbort)}) {
    m.set_buttons(b);
    link.pump(2);
    EXPECT_EQ(m.button_pins_low(), b);
    EXPECT_EQ(m.limit_pins(), 0u) << "a button is not a limit switch";
  }
  m.set_buttons(0);
  link.pump(2);
  EXPECT_EQ(m.button_pins_low(), 0u);
  // Held across a reset: the pins are driven again at the levels they have.
  m.set_buttons(core::kButtonAbort);
  m.reset(ResetCause::kExternal);
  link.pump(30);
  EXPECT_EQ(m.button_pins_low(), core::kButtonAbort);
}

TEST(HilBoard, NozzleAndValveStayUpAndClosedOutsideAJob) {
  AvrMachine m(SEALFW_ELF, PlantParams{}, 115200);
  hil::RawLink link(m);
  link.pump(50);
  ASSERT_EQ(link.hellos.size(), 1u);
  EXPECT_FALSE(m.nozzle_down());
  EXPECT_FALSE(m.valve_open());
  m.plant().set_switch_fault(LimitSwitch::kXMax, SwitchFault::kBrokenWire);
  link.pump(20);
  EXPECT_FALSE(m.nozzle_down());
}

// A job of `code` repeated, from a plant powered up at (30, 30) mm with its limits on (the
// switches work, far from the carriage); after `codes_before` codes, `offset` cycles into a
// millisecond, `s` gets stuck pressed. Returns the cycles until both motor outputs were off, or
// 0 if they were not off within 10 control periods. The outputs must then stay off.
uint64_t limit_cut_latency(DirectionCode code, LimitSwitch s, uint64_t offset, uint32_t codes_before) {
  PlantParams p;
  p.limits = true;
  p.x.start_mm = 30.0;
  p.y.start_mm = 30.0;
  AvrMachine m(SEALFW_ELF, p, 115200);
  hil::RawLink link(m);
  std::vector<core::CodeDone> done;
  m.set_code_done([&](const core::CodeDone& d) { done.push_back(d); });
  link.pump(30);
  int32_t sx = 0, sy = 0;
  if (!hil::prepare_job_here(link, &sx, &sy)) return 0;
  done.clear();
  const std::vector<DirectionCode> codes(40, code);
  EXPECT_TRUE(hil::start_codes(link, codes, sx, sy));
  link.pump_until([&] { return done.size() >= codes_before; }, 10'000);
  EXPECT_GE(done.size(), codes_before) << "the job did not get going";
  m.advance_cycles(offset);
  EXPECT_NE(m.drive_x(), 0) << "X must be driven when " << switch_name(s) << " trips";
  EXPECT_NE(m.drive_y(), 0) << "Y must be driven when " << switch_name(s) << " trips";
  m.plant().set_switch_fault(s, SwitchFault::kStuckPressed);
  const uint64_t pressed = m.cycles();
  while ((m.drive_x() != 0 || m.drive_y() != 0) && m.cycles() - pressed < 10 * kControlPeriodCycles) {
    m.advance_cycles(50);
  }
  const uint64_t latency = m.cycles() - pressed;
  const bool off = m.drive_x() == 0 && m.drive_y() == 0;
  // And they stay off while the switch reads pressed: the board refuses a drive toward it
  // (whatever the core asks) and, with the core's limit logic, the core latches FAULT(LIMIT).
  for (int i = 0; i < 100; ++i) {
    link.step();
    EXPECT_EQ(m.drive_x(), 0) << i << " ms after " << switch_name(s) << " tripped";
    EXPECT_EQ(m.drive_y(), 0) << i << " ms after " << switch_name(s) << " tripped";
  }
  return off ? latency : 0;
}

TEST(HilBoard, ArmedLimitSwitchCutsBothMotorOutputsInItsInterrupt) {
  struct Case {
    DirectionCode code;
    LimitSwitch s;
    uint64_t offset;
  };
  // Each switch with the drive toward it, at several phases of the 1 ms control period.
  const Case cases[] = {
      {DirectionCode::kNorthEast, LimitSwitch::kXMax, 0},
      {DirectionCode::kNorthEast, LimitSwitch::kYMax, 8000},
      {DirectionCode::kSouthWest, LimitSwitch::kXMin, 3000},
      {DirectionCode::kSouthWest, LimitSwitch::kYMin, 15900},
  };
  uint64_t worst = 0;
  for (size_t i = 0; i < std::size(cases); ++i) {
    const uint64_t latency = limit_cut_latency(cases[i].code, cases[i].s, cases[i].offset,
                                               6 + static_cast<uint32_t>(i));
    ASSERT_GT(latency, 0u) << switch_name(cases[i].s) << ": the motors were not cut";
    std::printf("%s tripped %llu cycles into a step: both outputs off after %llu cycles\n",
                switch_name(cases[i].s), static_cast<unsigned long long>(cases[i].offset),
                static_cast<unsigned long long>(latency));
    worst = std::max(worst, latency);
  }
  EXPECT_LE(worst, kControlPeriodCycles) << "worst limit-switch latency " << worst << " cycles";
  // The interrupt cuts, not the next control period: the harness drives the pin at its next
  // 50-cycle slice, then the ISR takes a few dozen cycles (more if an encoder edge is being
  // counted or interrupts are briefly off).
  EXPECT_LE(worst, 1000u) << "the cut should come from the pin-change interrupt";
}

TEST(HilBoard, SwitchTrippingBehindAMovingAxisCutsNothing) {
  // Moving +X +Y, the min switches are behind the carriage: a press (here a broken wire on
  // both) is not a reason to stop; the job keeps driving both axes.
  PlantParams p;
  p.limits = true;
  p.x.start_mm = 30.0;
  p.y.start_mm = 30.0;
  AvrMachine m(SEALFW_ELF, p, 115200);
  hil::RawLink link(m);
  std::vector<core::CodeDone> done;
  m.set_code_done([&](const core::CodeDone& d) { done.push_back(d); });
  link.pump(30);
  int32_t sx = 0, sy = 0;
  ASSERT_TRUE(hil::prepare_job_here(link, &sx, &sy));
  done.clear();
  const std::vector<DirectionCode> codes(40, DirectionCode::kNorthEast);
  ASSERT_TRUE(hil::start_codes(link, codes, sx, sy));
  ASSERT_TRUE(link.pump_until([&] { return done.size() >= 5; }, 10'000));
  m.plant().set_switch_fault(LimitSwitch::kXMin, SwitchFault::kBrokenWire);
  m.plant().set_switch_fault(LimitSwitch::kYMin, SwitchFault::kBrokenWire);
  link.pump(5);
  ASSERT_EQ(m.limit_pins(), bit(LimitSwitch::kXMin) | bit(LimitSwitch::kYMin));
  const size_t done_then = done.size();
  int driven_ms = 0;
  for (int i = 0; i < 200; ++i) {
    link.step();
    if (m.drive_x() > 0 && m.drive_y() > 0) ++driven_ms;
  }
  EXPECT_GE(driven_ms, 190) << "both axes keep driving away from the pressed switches";
  EXPECT_GT(done.size(), done_then + 1) << "the job goes on";
  const std::optional<StatusMsg> st = link.status();
  ASSERT_TRUE(st.has_value());
  EXPECT_EQ(st->state, ControllerState::kRunning);
  EXPECT_NE(st->fault, FaultCode::kLimit);
}

}  // namespace
}  // namespace autoseal::sim
