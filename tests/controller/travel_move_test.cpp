// Travel moves: the point-to-point generator alone (a straight line, both axes arriving
// together and exactly, the speed and acceleration bounded along the line, a stop that brakes),
// then MOVE_TO and JOG on the simulated machine: landing within 0.05 mm, valve closed and nozzle
// up throughout, the refusals, the dead-man of a continuous jog, the soft limit, and a job that
// starts at its start point.
#include <algorithm>
#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "autoseal/core/travel_move.h"
#include "rig.h"

namespace autoseal::test {
namespace {

constexpr double kCountsPerMm = 1920.0 / 5.0;

struct Line {
  int32_t from_x, from_y, to_x, to_y;
};

class TravelMoveLine : public testing::TestWithParam<Line> {};

TEST_P(TravelMoveLine, StaysOnTheLineAndArrivesExactlyWithinTheSpeedAndAcceleration) {
  const Line l = GetParam();
  core::TravelMove move;
  move.hold(l.from_x, l.from_y);
  constexpr int32_t kSpeed = 2000;
  constexpr int32_t kAccel = 30;
  move.start(l.to_x, l.to_y, kSpeed, kAccel, 24);
  const double dx = l.to_x - l.from_x;
  const double dy = l.to_y - l.from_y;
  const double length = std::hypot(dx, dy);
  double last_x = l.from_x, last_y = l.from_y, last_speed = 0;
  int ticks = 0;
  while (!move.arrived() && ticks < 10000000) {
    move.tick(false);
    ++ticks;
    const double x = move.x(), y = move.y();
    if (length > 0) {
      // Distance from the line, counts.
      const double off = std::abs((x - l.from_x) * dy - (y - l.from_y) * dx) / length;
      ASSERT_LE(off, 1.5) << "tick " << ticks;
    }
    const double speed = std::hypot(x - last_x, y - last_y);  // counts per tick, whole counts
    ASSERT_LE(speed, kSpeed / 256.0 + 1.5) << "tick " << ticks;
    const double v = std::hypot(move.velocity_x_q8(), move.velocity_y_q8());
    // At most the acceleration (or the crawl speed, 24, which it starts at) along the line.
    ASSERT_LE(std::abs(v - last_speed), std::max(kAccel * 1.02, 24 * 1.42) + 1) << "tick " << ticks;
    last_speed = v;
    last_x = x;
    last_y = y;
  }
  EXPECT_TRUE(move.arrived());
  EXPECT_EQ(move.x(), l.to_x);
  EXPECT_EQ(move.y(), l.to_y);
  EXPECT_FALSE(move.moving());
  EXPECT_EQ(move.error_x_q8(l.to_x), 0);
  EXPECT_EQ(move.error_y_q8(l.to_y), 0);
  // The trapezoid's time, roughly: length / speed + speed / accel.
  if (length > 0) {
    const double expected = length / (kSpeed / 256.0) + kSpeed / double(kAccel);
    EXPECT_LT(ticks, expected * 1.2 + 50);
  }
}

INSTANTIATE_TEST_SUITE_P(
    Lines, TravelMoveLine,
    testing::Values(Line{0, 0, 100000, 37000}, Line{5000, -3000, -120000, 41000},
                    Line{0, 0, 0, -150000}, Line{7, 7, 7, 7}, Line{0, 0, 3, 1},
                    Line{0, 0, 20000, 20000}, Line{-1000000, 0, 1000000, 1},
                    Line{100, 100, 95, 300}));

TEST(TravelMove, StopBrakesToRestAndTheMoveEndsThere) {
  core::TravelMove move;
  move.hold(0, 0);
  move.start(200000, 0, 2000, 30, 24);
  for (int i = 0; i < 2000; ++i) move.tick(false);
  ASSERT_TRUE(move.moving());
  int ticks = 0;
  while (move.moving()) {
    move.tick(true);
    ++ticks;
  }
  EXPECT_LE(ticks, 2000 / 30 + 1);
  EXPECT_FALSE(move.arrived());
  const int32_t x = move.x();
  for (int i = 0; i < 100; ++i) move.tick(true);
  EXPECT_EQ(move.x(), x) << "at rest";
  // A new move from there.
  move.start(0, 0, 2000, 30, 24);
  while (!move.arrived()) move.tick(false);
  EXPECT_EQ(move.x(), 0);
}

// --- MOVE_TO and JOG on the machine -------------------------------------------------------

double machine_mm(Rig& rig, sim::Axis axis, double zero_mm) {
  return rig.machine.plant().position_mm(axis) - zero_mm;
}

// A homed rig, and where machine zero lies on the table.
struct Homed {
  Rig rig;
  double zero_x = 0, zero_y = 0;
  explicit Homed(core::ControllerConfig config = {}) : rig(config) {
    EXPECT_TRUE(rig.home()) << rig.describe();
    zero_x = rig.machine.plant().position_mm(sim::Axis::kX) -
             rig.controller().machine_x_counts() / kCountsPerMm;
    zero_y = rig.machine.plant().position_mm(sim::Axis::kY) -
             rig.controller().machine_y_counts() / kCountsPerMm;
  }
};

TEST(MoveTo, LandsWithin005mmOnAStraightLineValveClosedNozzleUp) {
  Homed h;
  Rig& rig = h.rig;
  const std::vector<std::pair<double, double>> targets = {
      {100.0, 50.0}, {480.5, 390.25}, {0.0, 0.0}, {250.0, 0.0}, {10.0, 399.9}, {500.0, 400.0}};
  for (const auto& [tx, ty] : targets) {
    SCOPED_TRACE(testing::Message() << "to " << tx << ", " << ty);
    const double x0 = machine_mm(rig, sim::Axis::kX, h.zero_x);
    const double y0 = machine_mm(rig, sim::Axis::kY, h.zero_y);
    const int32_t cx = static_cast<int32_t>(std::lround(tx * kCountsPerMm));
    const int32_t cy = static_cast<int32_t>(std::lround(ty * kCountsPerMm));
    const uint8_t seq = rig.send(MoveToMsg{cx, cy, 0});
    EXPECT_EQ(rig.ack(seq).state, ControllerState::kMoving);
    bool outputs_ok = true;
    double worst_off_line = 0;
    const double len = std::hypot(tx - x0, ty - y0);
    ASSERT_TRUE(rig.run_until(
        [&] {
          const auto c = rig.machine.last_command();
          if (c.valve || c.nozzle_down) outputs_ok = false;
          const double x = machine_mm(rig, sim::Axis::kX, h.zero_x);
          const double y = machine_mm(rig, sim::Axis::kY, h.zero_y);
          if (len > 0) {
            worst_off_line = std::max(
                worst_off_line, std::abs((x - x0) * (ty - y0) - (y - y0) * (tx - x0)) / len);
          }
          return rig.state() != ControllerState::kMoving;
        },
        100000));
    ASSERT_EQ(rig.state(), ControllerState::kIdle) << rig.describe();
    EXPECT_TRUE(outputs_ok);
    EXPECT_LT(worst_off_line, 0.3) << "both axes arrive together";
    rig.step(200);  // motors off: nothing drifts
    EXPECT_NEAR(machine_mm(rig, sim::Axis::kX, h.zero_x), tx, 0.05);
    EXPECT_NEAR(machine_mm(rig, sim::Axis::kY, h.zero_y), ty, 0.05);
    EXPECT_FALSE(rig.controller().status().flags & kFlagValveOpen);
  }
}

TEST(MoveTo, RefusedUnhomedOutsideTheTravelAndWhileMoving) {
  core::ControllerConfig config;
  Rig rig(config);
  EXPECT_EQ(rig.nak(rig.send(MoveToMsg{1000, 1000, 0})).reason, NakReason::kNotHomed);
  ASSERT_TRUE(rig.home());
  const auto& u = rig.controller().units();
  EXPECT_EQ(rig.nak(rig.send(MoveToMsg{-1, 1000, 0})).reason, NakReason::kOutsideTravel);
  EXPECT_EQ(rig.nak(rig.send(MoveToMsg{1000, u.travel_y_counts + 1, 0})).reason,
            NakReason::kOutsideTravel);
  EXPECT_EQ(rig.ack(rig.send(MoveToMsg{u.travel_x_counts, u.travel_y_counts, 0})).state,
            ControllerState::kMoving);
  EXPECT_EQ(rig.nak(rig.send(MoveToMsg{0, 0, 0})).reason, NakReason::kBadState);
  EXPECT_EQ(rig.nak(rig.send(HomeMsg{kHomeX})).reason, NakReason::kBadState);
  rig.send(AbortMsg{});
  EXPECT_EQ(rig.state(), ControllerState::kIdle);
  EXPECT_EQ(rig.machine.last_command().drive_x, 0);
}

TEST(MoveTo, LinkLossBrakesToRestAndIdle) {
  Homed h;
  Rig& rig = h.rig;
  rig.send(MoveToMsg{static_cast<int32_t>(400 * kCountsPerMm), 0, 0});
  rig.run_until([] { return false; }, 2000);  // heartbeats: moving
  ASSERT_EQ(rig.state(), ControllerState::kMoving);
  ASSERT_TRUE(rig.run_until([&] { return rig.state() != ControllerState::kMoving; }, 2000, false));
  EXPECT_EQ(rig.state(), ControllerState::kIdle);
  EXPECT_NEAR(rig.machine.plant().velocity_mm_s(sim::Axis::kX), 0.0, 0.5);
  EXPECT_TRUE(rig.controller().homed()) << "a brake to rest keeps the position";
  EXPECT_EQ(rig.controller().status().hold_reason, HoldReason::kLinkLost) << "STATUS says why";
  rig.send(AbortMsg{});
  EXPECT_EQ(rig.controller().status().hold_reason, HoldReason::kNone)
      << "after an ABORT (or the abort button) the host must not move on";
}

TEST(Start, RefusedUnhomedOutsideTheTravelAndAwayFromTheStart) {
  Rig rig;
  EXPECT_EQ(rig.nak(rig.send(StartMsg{0, 10, 0, 0})).reason, NakReason::kNotHomed);
  ASSERT_TRUE(rig.home());
  EXPECT_EQ(rig.nak(rig.send(StartMsg{0, 10, -1, 0})).reason, NakReason::kOutsideTravel);
  EXPECT_EQ(rig.nak(rig.send(StartMsg{0, 10, 0, 321})).reason, NakReason::kOutsideTravel);
  EXPECT_EQ(rig.nak(rig.send(StartMsg{0, 10, 1, 0})).reason, NakReason::kNotAtStart);
  EXPECT_EQ(rig.ack(rig.send(StartMsg{0, 10, 0, 0})).state, ControllerState::kRunning);
}

TEST(Start, AJobAtItsStartExecutesItsFirstCodeToStartPlusStep) {
  Homed h;
  Rig& rig = h.rig;
  rig.job_start = {101, 77};
  std::vector<core::CodeDone> done;
  rig.machine.set_code_done([&](const core::CodeDone& d) { done.push_back(d); });
  rig.start(0, 3);
  EXPECT_NEAR(machine_mm(rig, sim::Axis::kX, h.zero_x), 101 * 1.25, 0.05) << "at the start";
  EXPECT_NEAR(machine_mm(rig, sim::Axis::kY, h.zero_y), 77 * 1.25, 0.05);
  rig.codes(0, {DirectionCode::kNorthEast, DirectionCode::kEast, DirectionCode::kSouth});
  const double step_mm = 1.25;
  double closest = 1e9;  // to the first code's point: the carriage passes through it
  ASSERT_TRUE(rig.run_until(
      [&] {
        closest = std::min(closest, std::hypot(machine_mm(rig, sim::Axis::kX, h.zero_x) - 102 * step_mm,
                                               machine_mm(rig, sim::Axis::kY, h.zero_y) - 78 * step_mm));
        return rig.state() == ControllerState::kIdle;
      },
      5000));
  ASSERT_EQ(done.size(), 3u);
  EXPECT_EQ(done[0].target.x, 102);
  EXPECT_EQ(done[0].target.y, 78);
  EXPECT_LE(closest, 0.05);
  EXPECT_NEAR(done[0].measured_x / kCountsPerMm, 102 * step_mm, 0.1) << "blended: done in passing";
  EXPECT_NEAR(done[0].measured_y / kCountsPerMm, 78 * step_mm, 0.1);
  EXPECT_EQ(done[2].target.x, 103);
  EXPECT_EQ(done[2].target.y, 77);
  // The job's last point, on the table.
  EXPECT_NEAR(machine_mm(rig, sim::Axis::kX, h.zero_x), 103 * step_mm, 0.05);
  EXPECT_NEAR(machine_mm(rig, sim::Axis::kY, h.zero_y), 77 * step_mm, 0.05);
  const StatusMsg s = rig.controller().status();
  EXPECT_EQ(s.position_x_steps, 103);
  EXPECT_EQ(s.position_y_steps, 77);
  EXPECT_EQ(s.job_end, JobEnd::kCompleted);
  EXPECT_FALSE(s.flags & kFlagNozzleDown) << "up again after the job";
}

TEST(Start, TheNozzleIsDownAndSettledBeforeTheFirstCodeMoves) {
  Homed h;
  Rig& rig = h.rig;
  rig.prepare_job();
  const uint8_t seq = rig.send(rig.start_msg(0, 5));
  ASSERT_EQ(rig.ack(seq).state, ControllerState::kRunning);
  rig.codes(0, std::vector<DirectionCode>(5, DirectionCode::kEast));
  const int32_t x0 = rig.controller().machine_x_counts();
  const uint32_t settle = rig.controller().config().nozzle_settle_ms;
  for (uint32_t t = 4; t + 2 < settle; ++t) {
    rig.step();
    ASSERT_TRUE(rig.machine.last_command().nozzle_down);
    ASSERT_FALSE(rig.machine.last_command().valve);
    ASSERT_NEAR(rig.controller().machine_x_counts(), x0, 2) << "moved before the nozzle settled";
  }
  ASSERT_TRUE(rig.run_until([&] { return rig.state() == ControllerState::kIdle; }, 5000));
  EXPECT_FALSE(rig.machine.last_command().nozzle_down);
}

TEST(Jog, ContinuousDeadManLeavesTheCarriageAtRestWithin300ms) {
  Homed h;
  Rig& rig = h.rig;
  ASSERT_TRUE(rig.move_to(static_cast<int32_t>(100 * kCountsPerMm),
                          static_cast<int32_t>(100 * kCountsPerMm)));
  const JogMsg jog{1000, 500, 0, 1};  // +X and a little +Y, at the travel speed
  rig.send(jog);
  ASSERT_EQ(rig.state(), ControllerState::kJogging);
  for (int i = 0; i < 10; ++i) {  // refreshed every 100 ms: it keeps going
    rig.step(98);
    rig.send(jog);
  }
  EXPECT_GT(rig.machine.plant().velocity_mm_s(sim::Axis::kX), 10.0);
  EXPECT_FALSE(rig.machine.last_command().valve);
  EXPECT_FALSE(rig.machine.last_command().nozzle_down);
  // The sender dies: no frame at all from here.
  const uint64_t last = rig.machine.elapsed_ms();
  uint64_t at_rest = 0;
  for (int t = 0; t < 1000 && at_rest == 0; ++t) {
    rig.step();
    if (std::abs(rig.machine.plant().velocity_mm_s(sim::Axis::kX)) < 0.2 &&
        std::abs(rig.machine.plant().velocity_mm_s(sim::Axis::kY)) < 0.2 &&
        rig.machine.elapsed_ms() - last > kJogDeadManMs) {
      at_rest = rig.machine.elapsed_ms();
    }
  }
  ASSERT_NE(at_rest, 0u);
  EXPECT_LE(at_rest - last, kJogStopMs);
  EXPECT_TRUE(rig.run_until([&] { return rig.state() == ControllerState::kIdle; }, 500, false));
}

TEST(Jog, BeforeHomingOnlySlowAndWithoutSoftLimits) {
  core::ControllerConfig config;
  Rig rig(config, machine_plant(config, 200.0, 200.0));
  EXPECT_EQ(rig.nak(rig.send(JogMsg{480, 0, 10000, 0})).reason, NakReason::kNotHomed);
  const uint8_t seq = rig.send(JogMsg{-960, 0, 4000, 0});  // 2.5 mm at 4 mm/s
  EXPECT_EQ(rig.ack(seq).state, ControllerState::kJogging);
  ASSERT_TRUE(rig.run_until([&] { return rig.state() == ControllerState::kIdle; }, 3000));
  EXPECT_NEAR(rig.machine.plant().position_mm(sim::Axis::kX), 197.5, 0.07);
  EXPECT_NEAR(rig.controller().machine_x_counts(), -960, 24);
}

TEST(Jog, RelativeAndContinuousStopInsideTheTravelWhenHomed) {
  Homed h;
  Rig& rig = h.rig;
  const auto& u = rig.controller().units();
  EXPECT_EQ(rig.nak(rig.send(JogMsg{-100, 0, 0, 0})).reason, NakReason::kOutsideTravel);
  ASSERT_EQ(rig.ack(rig.send(JogMsg{3840, 1920, 0, 0})).state, ControllerState::kJogging);
  ASSERT_TRUE(rig.run_until([&] { return rig.state() == ControllerState::kIdle; }, 5000));
  EXPECT_NEAR(machine_mm(rig, sim::Axis::kX, h.zero_x), 10.0, 0.07);
  EXPECT_NEAR(machine_mm(rig, sim::Axis::kY, h.zero_y), 5.0, 0.07);
  // Continuous toward -X, refreshed: it stops at the soft limit, on no switch.
  const JogMsg jog{-1, 0, 0, 1};
  rig.send(jog);
  for (int i = 0; i < 15; ++i) {
    rig.step(98);
    rig.send(jog);
    ASSERT_NE(rig.state(), ControllerState::kFault) << rig.describe();
  }
  EXPECT_NEAR(rig.controller().machine_x_counts(), 0, 24);
  EXPECT_FALSE(rig.machine.plant().switch_pressed_truth(sim::LimitSwitch::kXMin));
  // JOG(0, 0) stops a jog.
  rig.send(JogMsg{0, 1, 0, 1});
  rig.step(50);
  rig.send(JogMsg{0, 0, 0, 0});
  ASSERT_TRUE(rig.run_until([&] { return rig.state() == ControllerState::kIdle; }, 400));
  EXPECT_LT(rig.controller().machine_y_counts(), u.travel_y_counts);
}


// A step jog moves its step: the carriage comes to rest within the completion tolerance of
// where it started plus the step, for sealcal's jog steps (10, 0.1 and 1 mm, in that order: a
// short step after a long one), along either axis and both ways.
TEST(Jog, AStepEndsItsStepAwayWithinTheTolerance) {
  Homed h;
  Rig& rig = h.rig;
  ASSERT_TRUE(rig.move_to(38400, 38400)) << rig.describe();
  const int32_t tolerance = rig.controller().config().tolerance_counts;
  for (const int32_t step : {3840, 38, 384}) {
    for (const auto& [ux, uy] : {std::pair{1, 0}, std::pair{-1, 0}, std::pair{0, 1}, std::pair{0, -1}}) {
      SCOPED_TRACE(testing::Message() << "step " << step << " along " << ux << "," << uy);
      rig.step(300);  // at rest
      const int32_t x0 = rig.controller().machine_x_counts();
      const int32_t y0 = rig.controller().machine_y_counts();
      ASSERT_EQ(rig.ack(rig.send(JogMsg{ux * step, uy * step, 0, 0})).state, ControllerState::kJogging);
      ASSERT_TRUE(rig.run_until([&] { return rig.state() == ControllerState::kIdle; }, 5000));
      rig.step(300);  // motors off: whatever coasting there is ends
      EXPECT_NEAR(rig.controller().machine_x_counts(), x0 + ux * step, tolerance / 2);
      EXPECT_NEAR(rig.controller().machine_y_counts(), y0 + uy * step, tolerance / 2);
    }
  }
}

// A homed carriage may rest up to the completion tolerance outside an edge of the travel (a
// move to the edge lands within it). A step jog along the other axis is still taken: only the
// axes a step jog moves are checked against the travel.
TEST(Jog, AStepAlongOneAxisIsTakenWhileTheOtherRestsJustOutsideTheTravel) {
  Homed h;
  Rig& rig = h.rig;
  ASSERT_TRUE(rig.move_to(0, 3840)) << rig.describe();
  // Push the carriage a few counts past X's edge, motors off, and let it come to rest.
  sim::Plant& plant = rig.machine.plant();
  for (int ms = 0; ms < 400 && rig.controller().machine_x_counts() > -4; ++ms) {
    plant.set_drive(sim::Axis::kX, -60);
    plant.advance(0.001);
    rig.step();
  }
  rig.step(200);
  const int32_t x = rig.controller().machine_x_counts();
  ASSERT_LT(x, 0);
  ASSERT_GE(x, -rig.controller().config().tolerance_counts);
  ASSERT_EQ(rig.ack(rig.send(JogMsg{0, 480, 0, 0})).state, ControllerState::kJogging);
  ASSERT_TRUE(rig.run_until([&] { return rig.state() == ControllerState::kIdle; }, 3000));
  EXPECT_NEAR(rig.controller().machine_y_counts(), 3840 + 480, 24);
  // A step jog that would end outside on the axis it moves is still refused.
  EXPECT_EQ(rig.nak(rig.send(JogMsg{-100, 0, 0, 0})).reason, NakReason::kOutsideTravel);
}
}  // namespace
}  // namespace autoseal::test

namespace autoseal::test {
namespace {

TEST(MachineUnits, TheSettingsInCountsAndQ8AreExactInThirtyTwoBits) {
  const core::MachineUnits u = core::machine_units(core::ControllerConfig{});
  EXPECT_EQ(u.travel_x_counts, 500 * 384);
  EXPECT_EQ(u.travel_y_counts, 400 * 384);
  EXPECT_EQ(u.travel_x_steps, 400);
  EXPECT_EQ(u.travel_y_steps, 320);
  EXPECT_EQ(u.travel_speed_q8, 20 * 384 * 256 / 1000);  // 20 um per tick
  EXPECT_EQ(u.homing_pulloff_counts, 768);
  // Other geometries against 64-bit arithmetic, the extremes of the ranges included.
  for (const auto& [cpr, lead] : std::vector<std::pair<uint16_t, uint16_t>>{
           {1920, 5000}, {4, 65535}, {65535, 100}, {4000, 2000}, {12345, 777}}) {
    core::ControllerConfig c;
    c.counts_per_rev = cpr;
    c.lead_um = lead;
    c.step_um = lead;  // counts_per_step = counts_per_rev, in range
    c.travel_x_mm = 2000;
    c.homing_backoff_um = 20000;
    const core::MachineUnits v = core::machine_units(c);
    EXPECT_EQ(v.travel_x_counts, static_cast<int64_t>(2000000) * cpr / lead) << cpr << " " << lead;
    EXPECT_EQ(v.homing_backoff_counts, static_cast<int64_t>(20000) * cpr / lead);
    const int64_t q8 = static_cast<int64_t>(c.travel_speed_mm_s) * cpr * 256 / lead;
    EXPECT_EQ(v.travel_speed_q8, std::min<int64_t>(q8, 16384));
  }
}

TEST(MoveTo, AtTheRequestedSpeed) {
  Rig rig;
  ASSERT_TRUE(rig.home());
  const uint64_t t0 = rig.machine.elapsed_ms();
  ASSERT_TRUE(rig.move_to(static_cast<int32_t>(10 * kCountsPerMm), 0, 5000));  // 10 mm at 5 mm/s
  const double s = static_cast<double>(rig.machine.elapsed_ms() - t0) / 1000.0;
  EXPECT_GT(s, 2.0);
  EXPECT_LT(s, 2.6);
  EXPECT_NEAR(rig.controller().machine_x_counts(), 3840, 12);
}

}  // namespace
}  // namespace autoseal::test
