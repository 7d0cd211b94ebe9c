// HOME on the simulated machine (plant limits on, its travel the controller's): from power-up
// positions all over the table, on a switch and against the hard stops, it ends homed with
// machine zero in the same place; a switch that never triggers, one stuck pressed and a broken
// wire each end in a fault naming the axis, motors off, in bounded time. Valve closed and nozzle
// up throughout.
#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "rig.h"

namespace autoseal::test {
namespace {

constexpr double kCountsPerMm = 1920.0 / 5.0;

// Where machine zero lies on the table: the carriage's table position minus its machine one.
double zero_mm(Rig& rig, sim::Axis axis) {
  const int32_t counts = axis == sim::Axis::kX ? rig.controller().machine_x_counts()
                                               : rig.controller().machine_y_counts();
  return rig.machine.plant().position_mm(axis) - counts / kCountsPerMm;
}

// Steps until HOMING ends, checking the outputs every period; returns the simulated ms it took.
uint64_t run_homing(Rig& rig, uint8_t axes, bool* outputs_ok) {
  const uint64_t t0 = rig.machine.elapsed_ms();
  const uint8_t seq = rig.send(HomeMsg{axes});
  EXPECT_EQ(rig.ack(seq).state, ControllerState::kHoming);
  *outputs_ok = true;
  rig.run_until(
      [&] {
        const core::ActuatorCommand c = rig.machine.last_command();
        if (c.valve || c.nozzle_down) *outputs_ok = false;
        return rig.state() != ControllerState::kHoming;
      },
      200000);
  return rig.machine.elapsed_ms() - t0;
}

TEST(Homing, FromTwentyPowerUpPositionsEndsHomedAndMachineZeroRepeats) {
  const core::ControllerConfig config;
  // Table mm; the min switches trip at -2, the hard stops are at -8 and travel + 8.
  const std::vector<std::pair<double, double>> positions = {
      {-8.0, -8.0},    // against both min hard stops, both switches pressed
      {-3.0, 150.0},   // on the X-min switch
      {250.0, -2.5},   // on the Y-min switch
      {508.0, 408.0},  // against both max hard stops (on the max switches)
      {503.0, 10.0},   // on the X-max switch
      {0.0, 0.0},      {1.0, 0.5},    {5.0, 3.0},     {20.0, 390.0},  {499.0, 1.0},
      {120.5, 77.7},   {333.3, 222.2}, {60.0, 301.0}, {450.0, 350.0}, {12.0, 200.0},
      {400.0, 40.0},   {-1.9, -1.9},  {2.5, 399.0},   {250.0, 200.0}, {480.0, 404.0},
  };
  ASSERT_EQ(positions.size(), 20u);
  std::vector<double> zeros_x;
  std::vector<double> zeros_y;
  uint64_t seed = 1;
  for (const auto& [x, y] : positions) {
    SCOPED_TRACE(testing::Message() << "power-up at " << x << ", " << y);
    sim::PlantParams plant = machine_plant(config, x, y);
    plant.seed = seed++;  // the switches' noise and bounce differ from run to run
    Rig rig(config, plant);
    EXPECT_FALSE(rig.controller().homed());
    bool outputs_ok = false;
    run_homing(rig, kHomeX | kHomeY, &outputs_ok);
    ASSERT_EQ(rig.state(), ControllerState::kIdle) << rig.describe();
    EXPECT_TRUE(outputs_ok) << "valve open or nozzle down while homing";
    EXPECT_TRUE(rig.controller().homed());
    rig.step(2);
    const StatusMsg s = rig.controller().status();
    EXPECT_NE(s.flags & kFlagHomed, 0);
    EXPECT_NEAR(s.machine_x_counts, 0, config.tolerance_counts);
    EXPECT_NEAR(s.machine_y_counts, 0, config.tolerance_counts);
    EXPECT_EQ(s.inputs & 0x0F, 0) << "no switch pressed at machine zero";
    zeros_x.push_back(zero_mm(rig, sim::Axis::kX));
    zeros_y.push_back(zero_mm(rig, sim::Axis::kY));
    // Machine zero is the pull-off (2 mm) beyond the min switch's trip point (-2 mm).
    EXPECT_NEAR(zeros_x.back(), 0.0, 0.05);
    EXPECT_NEAR(zeros_y.back(), 0.0, 0.05);
  }
  const auto [min_x, max_x] = std::minmax_element(zeros_x.begin(), zeros_x.end());
  const auto [min_y, max_y] = std::minmax_element(zeros_y.begin(), zeros_y.end());
  EXPECT_LE(*max_x - *min_x, 0.02) << "X machine zero spread";
  EXPECT_LE(*max_y - *min_y, 0.02) << "Y machine zero spread";
}

TEST(Homing, OneAxisAloneHomesOnlyThatAxis) {
  const core::ControllerConfig config;
  Rig rig(config, machine_plant(config, 40.0, 30.0));
  bool outputs_ok = false;
  run_homing(rig, kHomeY, &outputs_ok);
  ASSERT_EQ(rig.state(), ControllerState::kIdle) << rig.describe();
  EXPECT_EQ(rig.controller().homed_axes(), kHomeY);
  EXPECT_FALSE(rig.controller().homed());
  EXPECT_NEAR(rig.machine.plant().position_mm(sim::Axis::kX), 40.0, 0.05) << "X stayed";
  run_homing(rig, kHomeX, &outputs_ok);
  EXPECT_TRUE(rig.controller().homed());
}

struct FailureCase {
  sim::Axis axis;
  bool min_switch;
  sim::SwitchFault fault;
  FaultCode expected;
  uint8_t detail;
  bool far_end;  // power-up at the far end of the travel (the longest seek), else mid-travel
};

class HomingFailure : public testing::TestWithParam<FailureCase> {};

TEST_P(HomingFailure, EndsInAFaultNamingTheAxisMotorsOffInBoundedTime) {
  const FailureCase c = GetParam();
  const core::ControllerConfig config;
  sim::PlantParams plant =
      c.far_end ? machine_plant(config, config.travel_x_mm, config.travel_y_mm)
                : machine_plant(config, config.travel_x_mm / 2.0, config.travel_y_mm / 2.0);
  sim::AxisParams& axis = c.axis == sim::Axis::kX ? plant.x : plant.y;
  (c.min_switch ? axis.min_switch_fault : axis.max_switch_fault) = c.fault;
  Rig rig(config, plant);
  bool outputs_ok = false;
  const uint64_t ms = run_homing(rig, c.axis == sim::Axis::kX ? kHomeX : kHomeY, &outputs_ok);
  ASSERT_EQ(rig.state(), ControllerState::kFault) << rig.describe();
  EXPECT_EQ(rig.controller().fault(), c.expected) << rig.describe();
  EXPECT_EQ(rig.controller().fault_detail(), c.detail) << rig.describe();
  EXPECT_FALSE(rig.controller().homed());
  EXPECT_TRUE(outputs_ok);
  const double travel_mm = c.axis == sim::Axis::kX ? config.travel_x_mm : config.travel_y_mm;
  EXPECT_LE(ms, static_cast<uint64_t>(travel_mm / config.homing_seek_mm_s * 1000.0) + 1000);
  rig.step(1);
  EXPECT_EQ(rig.machine.last_command().drive_x, 0);
  EXPECT_EQ(rig.machine.last_command().drive_y, 0);
  rig.step(3000);  // it coasts (the bridge is off)
  EXPECT_NEAR(rig.machine.plant().velocity_mm_s(c.axis), 0.0, 0.01) << "the carriage came to rest";
  EXPECT_EQ(rig.machine.last_command().drive_x, 0);
  EXPECT_EQ(rig.machine.last_command().drive_y, 0);
  // The words a user sees name the axis.
  const std::string words = fault_description(rig.controller().fault(), InternalFault::kNone,
                                              rig.controller().fault_detail());
  EXPECT_NE(words.find(c.axis == sim::Axis::kX ? "X" : "Y"), std::string::npos) << words;
}

using SF = sim::SwitchFault;
INSTANTIATE_TEST_SUITE_P(
    Switches, HomingFailure,
    testing::Values(
        FailureCase{sim::Axis::kX, true, SF::kNeverTriggers, FaultCode::kHomingFailed,
                    static_cast<uint8_t>(autoseal::HomingFailure::kXNotFound), true},
        FailureCase{sim::Axis::kY, true, SF::kNeverTriggers, FaultCode::kHomingFailed,
                    static_cast<uint8_t>(autoseal::HomingFailure::kYNotFound), true},
        FailureCase{sim::Axis::kX, true, SF::kStuckPressed, FaultCode::kHomingFailed,
                    static_cast<uint8_t>(autoseal::HomingFailure::kXStuck), false},
        FailureCase{sim::Axis::kY, true, SF::kStuckPressed, FaultCode::kHomingFailed,
                    static_cast<uint8_t>(autoseal::HomingFailure::kYStuck), false},
        FailureCase{sim::Axis::kX, true, SF::kBrokenWire, FaultCode::kHomingFailed,
                    static_cast<uint8_t>(autoseal::HomingFailure::kXStuck), false},
        FailureCase{sim::Axis::kY, true, SF::kBrokenWire, FaultCode::kHomingFailed,
                    static_cast<uint8_t>(autoseal::HomingFailure::kYStuck), false},
        // A max switch's broken wire: the back-off toward it trips it as a hard limit.
        FailureCase{sim::Axis::kX, false, SF::kBrokenWire, FaultCode::kLimit,
                    static_cast<uint8_t>(LimitSwitchId::kXMax), false},
        FailureCase{sim::Axis::kY, false, SF::kBrokenWire, FaultCode::kLimit,
                    static_cast<uint8_t>(LimitSwitchId::kYMax), false}));

TEST(Homing, AbortAndLinkLossStopItNotHomed) {
  const core::ControllerConfig config;
  {
    Rig rig(config, machine_plant(config, 200.0, 200.0));
    rig.send(HomeMsg{kHomeX | kHomeY});
    rig.run_until([] { return false; }, 1000);
    ASSERT_EQ(rig.state(), ControllerState::kHoming);
    rig.send(AbortMsg{});
    EXPECT_EQ(rig.state(), ControllerState::kIdle);
    EXPECT_EQ(rig.machine.last_command().drive_y, 0);
    EXPECT_FALSE(rig.controller().homed());
    EXPECT_EQ(rig.controller().status().hold_reason, HoldReason::kNone) << "not a link loss";
  }
  {
    Rig rig(config, machine_plant(config, 200.0, 200.0));
    rig.send(HomeMsg{kHomeX | kHomeY});
    rig.run_until([] { return false; }, 1000);  // heartbeats
    ASSERT_EQ(rig.state(), ControllerState::kHoming);
    // No frame for link_timeout_ms: brake to rest, IDLE.
    ASSERT_TRUE(rig.run_until([&] { return rig.state() != ControllerState::kHoming; }, 2000, false));
    EXPECT_EQ(rig.state(), ControllerState::kIdle);
    EXPECT_FALSE(rig.controller().homed());
    EXPECT_NEAR(rig.machine.plant().velocity_mm_s(sim::Axis::kY), 0.0, 0.5);
    // The host may home again after this stop (and only after this one): STATUS says why.
    EXPECT_EQ(rig.controller().status().hold_reason, HoldReason::kLinkLost);
    rig.send(HomeMsg{kHomeX | kHomeY});
    EXPECT_EQ(rig.state(), ControllerState::kHoming);
    EXPECT_EQ(rig.controller().status().hold_reason, HoldReason::kNone) << "a new motion clears it";
  }
}

}  // namespace
}  // namespace autoseal::test
