// Soft and hard limits on the simulated machine: a job's codes that would leave the travel,
// forced through raw frames (a sender would have refused the path), stop the carriage on the last
// lattice point inside with FAULT(SOFT_LIMIT) at that code; a limit switch pressed mid-job cuts
// the motors within the control period (the board's interrupt), latches FAULT(LIMIT) naming the
// switch and clears homed, so START is refused until HOME; CLEAR_FAULT works with the switch
// still pressed and only motion away from it is allowed.
#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "rig.h"

namespace autoseal::test {
namespace {

using D = DirectionCode;

TEST(Limits, SoftLimitInAJobStopsInsideTheTravelWithTheFaultAtThatCode) {
  const core::ControllerConfig config;
  Rig rig(config);
  const int32_t last_x = rig.controller().units().travel_x_steps;  // 400 steps = 500 mm
  rig.job_start = {last_x - 3, 100};
  rig.start(0, 10);
  bool pressed = false;
  rig.codes(0, std::vector<D>(10, D::kEast));  // codes 3.. would leave the travel
  ASSERT_TRUE(rig.run_until(
      [&] {
        pressed |= rig.machine.plant().switch_pressed_truth(sim::LimitSwitch::kXMax);
        return rig.state() != ControllerState::kRunning;
      },
      10000));
  EXPECT_EQ(rig.state(), ControllerState::kFault) << rig.describe();
  EXPECT_EQ(rig.controller().fault(), FaultCode::kSoftLimit);
  EXPECT_EQ(rig.controller().queue().done_index(), 3u) << "done_index is the code that leaves";
  EXPECT_FALSE(pressed) << "the max switch was never reached";
  rig.step(300);
  const int32_t cps = config.counts_per_step();
  EXPECT_NEAR(rig.controller().machine_x_counts(), last_x * cps, config.tolerance_counts);
  EXPECT_EQ(rig.machine.last_command().drive_x, 0);
  EXPECT_FALSE(rig.machine.last_command().valve);
  const StatusMsg s = rig.controller().status();
  EXPECT_EQ(s.fault, FaultCode::kSoftLimit);
  EXPECT_EQ(s.done_index, 3u);
  EXPECT_EQ(s.position_x_steps, last_x);
  EXPECT_EQ(s.job_end, JobEnd::kFault);
  EXPECT_TRUE(rig.controller().homed()) << "nothing went where it may not: still homed";
}

TEST(Limits, ASoftLimitAtTheJobsFirstCodeNeverMoves) {
  Rig rig;
  rig.job_start = {0, 0};
  rig.start(0, 2);
  rig.codes(0, {D::kSouthWest, D::kEast});
  ASSERT_TRUE(rig.run_until([&] { return rig.state() != ControllerState::kRunning; }, 3000));
  EXPECT_EQ(rig.controller().fault(), FaultCode::kSoftLimit);
  EXPECT_EQ(rig.controller().queue().done_index(), 0u);
  EXPECT_NEAR(rig.controller().machine_x_counts(), 0, 24);
}

TEST(Limits, ASwitchPressedMidJobCutsTheMotorsAndClearsHomed) {
  const core::ControllerConfig config;
  Rig rig(config);
  rig.start(0, 100);
  rig.codes(0, std::vector<D>(100, D::kEast));
  rig.run_until([] { return false; }, 600);
  ASSERT_EQ(rig.state(), ControllerState::kRunning);
  ASSERT_GT(rig.machine.last_command().drive_x, 0);
  // The X-max switch opens (a carriage or a hand pressed it) while X drives toward it.
  rig.machine.plant().set_switch_fault(sim::LimitSwitch::kXMax, sim::SwitchFault::kStuckPressed);
  rig.step(1);  // one control period: the core's own check (or the interrupt) cut the drives
  EXPECT_EQ(rig.machine.last_command().drive_x, 0);
  EXPECT_EQ(rig.machine.last_command().drive_y, 0);
  rig.step(1);
  EXPECT_EQ(rig.state(), ControllerState::kFault);
  EXPECT_EQ(rig.controller().fault(), FaultCode::kLimit);
  EXPECT_EQ(rig.controller().fault_detail(), static_cast<uint8_t>(LimitSwitchId::kXMax));
  EXPECT_FALSE(rig.controller().homed());
  EXPECT_EQ(std::string(fault_description(FaultCode::kLimit, InternalFault::kNone,
                                          rig.controller().fault_detail()))
                .find("X-max") != std::string::npos,
            true);
  rig.step(2);
  StatusMsg s{};
  bool reported = false;
  while (rig.pop(&s)) {
    reported |= s.fault == FaultCode::kLimit && (s.flags & kFlagHomed) == 0 &&
                (s.inputs & limit_switch_bit(LimitSwitchId::kXMax)) != 0;
  }
  EXPECT_TRUE(reported);
  // CLEAR_FAULT with the switch still pressed; a move toward it is refused, away allowed.
  EXPECT_EQ(rig.ack(rig.send(ClearFaultMsg{})).state, ControllerState::kIdle);
  EXPECT_EQ(rig.nak(rig.send(StartMsg{0, 10, rig.job_start.x, rig.job_start.y})).reason,
            NakReason::kNotHomed);
  EXPECT_EQ(rig.nak(rig.send(JogMsg{480, 0, 2000, 0})).reason, NakReason::kOutsideTravel);
  EXPECT_EQ(rig.ack(rig.send(JogMsg{-480, 0, 2000, 0})).state, ControllerState::kJogging);
  ASSERT_TRUE(rig.run_until([&] { return rig.state() != ControllerState::kJogging; }, 3000));
  EXPECT_EQ(rig.state(), ControllerState::kIdle) << rig.describe();
  // Homed again (the switch fixed), START is accepted again.
  rig.machine.plant().set_switch_fault(sim::LimitSwitch::kXMax, sim::SwitchFault::kNone);
  rig.prepare_job();
  EXPECT_EQ(rig.ack(rig.send(rig.start_msg(0, 10))).state, ControllerState::kRunning);
}

TEST(Limits, AHomedJogIntoAHardStopIsRefusedAndAnUnhomedOneTripsTheSwitch) {
  const core::ControllerConfig config;
  Rig rig(config, machine_plant(config, 5.0, 200.0));
  // Before homing there are no soft limits: a slow jog toward -X reaches the X-min switch.
  const JogMsg jog{-1, 0, 4000, 1};
  rig.send(jog);
  for (int i = 0; i < 40 && rig.state() == ControllerState::kJogging; ++i) {
    rig.step(98);
    rig.send(jog);
  }
  ASSERT_EQ(rig.state(), ControllerState::kFault) << rig.describe();
  EXPECT_EQ(rig.controller().fault(), FaultCode::kLimit);
  EXPECT_EQ(rig.controller().fault_detail(), static_cast<uint8_t>(LimitSwitchId::kXMin));
  // The switch tripped while the plant moved: the board's interrupt cut the drives at once.
  EXPECT_NE(rig.machine.limit_trips_seen() & limit_switch_bit(LimitSwitchId::kXMin), 0);
  EXPECT_GT(rig.machine.plant().position_mm(sim::Axis::kX), -8.0 + 0.5) << "stopped before the stop";
  // HOME works from on the switch after CLEAR_FAULT.
  EXPECT_EQ(rig.ack(rig.send(ClearFaultMsg{})).state, ControllerState::kIdle);
  EXPECT_TRUE(rig.home()) << rig.describe();
}

}  // namespace
}  // namespace autoseal::test
