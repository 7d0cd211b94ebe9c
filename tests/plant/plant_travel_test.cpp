// The plant's travel: hard stops, the four limit switches (trip point, hysteresis, bounce,
// repeatability, faults), the unknown power-up position, and the defaults today's jobs rely on.
#include <algorithm>
#include <cmath>
#include <functional>
#include <stdexcept>
#include <vector>

#include <gtest/gtest.h>

#include "autoseal/sim/plant.h"

namespace autoseal::sim {
namespace {

constexpr LimitSwitch kAllSwitches[] = {LimitSwitch::kXMin, LimitSwitch::kXMax, LimitSwitch::kYMin,
                                        LimitSwitch::kYMax};
// Slow enough that the carriage moves well under a micrometre per substep (about 2 mm/s).
constexpr int kSlowPwm = 40;
constexpr int kFullPwm = 255;

PlantParams with_limits() {
  PlantParams p;
  p.limits = true;
  return p;
}

const AxisParams& axis_params(const PlantParams& p, Axis a) { return a == Axis::kX ? p.x : p.y; }
AxisParams& axis_params(PlantParams& p, Axis a) { return a == Axis::kX ? p.x : p.y; }

double trip_point(const PlantParams& p, LimitSwitch s) {
  const TravelLayout t = travel_layout(axis_params(p, axis_of(s)));
  return is_min_switch(s) ? t.min_switch_mm : t.max_switch_mm;
}

double stop_point(const PlantParams& p, LimitSwitch s) {
  const TravelLayout t = travel_layout(axis_params(p, axis_of(s)));
  return is_min_switch(s) ? t.min_stop_mm : t.max_stop_mm;
}

// Drive toward the end the switch guards.
int toward(LimitSwitch s, int pwm) { return is_min_switch(s) ? -pwm : pwm; }

// Advances one substep at a time with `pwm` on `axis` until `done` holds; false after `max_s`.
bool run_until(Plant& plant, Axis axis, int pwm, double max_s, const std::function<bool()>& done) {
  plant.set_drive(axis, pwm);
  const double dt = plant.params().substep_s;
  const double end = plant.time_s() + max_s;
  while (plant.time_s() < end) {
    plant.advance(dt);
    if (done()) return true;
  }
  return false;
}

TEST(PlantTravel, EachHardStopStallsTheCarriage) {
  for (const LimitSwitch s : kAllSwitches) {
    SCOPED_TRACE(switch_name(s));
    PlantParams p = with_limits();
    const Axis axis = axis_of(s);
    const double stop = stop_point(p, s);
    axis_params(p, axis).start_mm = stop + (is_min_switch(s) ? 15.0 : -15.0);
    Plant plant(p);
    plant.set_drive(axis, toward(s, kFullPwm));
    plant.advance(2.0);  // 15 mm at full drive takes well under a second
    EXPECT_NEAR(plant.position_mm(axis), stop, 1e-9);
    EXPECT_EQ(plant.velocity_mm_s(axis), 0.0);
    const int32_t count = plant.encoder_count(axis);
    EXPECT_NEAR(count, toward(s, 1) * 15.0 * 384, 1.0);  // 1920 counts per 5 mm lead
    plant.advance(1.0);
    EXPECT_EQ(plant.encoder_count(axis), count);
    const double stall_a = p.motor.stall_current_a * (p.motor.supply_v - p.motor.driver_drop_v) /
                           p.motor.supply_v;
    EXPECT_NEAR(std::abs(plant.current_a(axis)), stall_a, 0.01 * stall_a);
    EXPECT_TRUE(plant.switch_pressed_truth(s));
    EXPECT_TRUE(plant.limit_input(s));
    // Away from the stop it moves again.
    plant.set_drive(axis, -toward(s, kFullPwm));
    plant.advance(0.5);
    EXPECT_GT(std::abs(plant.position_mm(axis) - stop), 2.0);
  }
}

TEST(PlantTravel, EachSwitchTripsAtItsPointAndReleasesWithTheHysteresis) {
  for (const LimitSwitch s : kAllSwitches) {
    SCOPED_TRACE(switch_name(s));
    PlantParams p = with_limits();
    p.switches.bounce_ms = 0;
    const Axis axis = axis_of(s);
    const double trip = trip_point(p, s);
    axis_params(p, axis).start_mm = trip + (is_min_switch(s) ? 1.0 : -1.0);
    Plant plant(p);
    EXPECT_FALSE(plant.switch_pressed_truth(s));
    EXPECT_FALSE(plant.limit_input(s));
    ASSERT_TRUE(run_until(plant, axis, toward(s, kSlowPwm), 5.0, [&] { return plant.limit_input(s); }));
    const double tripped_at = plant.position_mm(axis);
    const double step_mm = std::abs(plant.velocity_mm_s(axis)) * p.substep_s;
    ASSERT_LT(step_mm, 0.5e-3);
    EXPECT_NEAR(tripped_at, trip, p.switches.repeatability_mm + step_mm);
    EXPECT_TRUE(plant.switch_pressed_truth(s));
    // Back out slowly: it stays pressed until the hysteresis is crossed.
    plant.set_drive(axis, 0);
    plant.advance(0.5);
    ASSERT_TRUE(run_until(plant, axis, -toward(s, kSlowPwm), 5.0, [&] { return !plant.limit_input(s); }));
    const double released_at = plant.position_mm(axis);
    EXPECT_NEAR(std::abs(released_at - tripped_at), p.switches.hysteresis_mm, 2 * step_mm);
    EXPECT_FALSE(plant.switch_pressed_truth(s));
    // The other three never saw the carriage.
    for (const LimitSwitch other : kAllSwitches) {
      if (other != s) {
        EXPECT_FALSE(plant.limit_input(other)) << switch_name(other);
      }
    }
  }
}

TEST(PlantTravel, BounceChattersAndSettlesWithinItsTime) {
  PlantParams p = with_limits();
  p.x.start_mm = -1.0;
  const double bounce_s = p.switches.bounce_ms * 1e-3;
  for (const int direction : {-1, +1}) {  // press, then release
    SCOPED_TRACE(direction);
    Plant plant(p);
    if (direction > 0) {
      ASSERT_TRUE(run_until(plant, Axis::kX, -kSlowPwm, 5.0,
                            [&] { return plant.switch_pressed_truth(LimitSwitch::kXMin); }));
      plant.set_drive(Axis::kX, 0);
      plant.advance(0.5);
    }
    const bool before = plant.switch_pressed_truth(LimitSwitch::kXMin);
    ASSERT_TRUE(run_until(plant, Axis::kX, direction * kSlowPwm, 5.0, [&] {
      return plant.switch_pressed_truth(LimitSwitch::kXMin) != before;
    }));
    const double changed_at = plant.time_s();
    const bool after = !before;
    bool level = plant.limit_input(LimitSwitch::kXMin);
    EXPECT_EQ(level, after);  // the first touch
    int toggles = 0;
    run_until(plant, Axis::kX, direction * kSlowPwm, 2 * bounce_s, [&] {
      const bool now = plant.limit_input(LimitSwitch::kXMin);
      if (now != level) ++toggles;
      level = now;
      if (plant.time_s() >= changed_at + bounce_s) {
        EXPECT_EQ(now, after) << plant.time_s();
      }
      return false;
    });
    EXPECT_GE(toggles, 4);  // 3 ms of toggles 0.05 to 0.5 ms apart
    EXPECT_EQ(plant.switch_pressed_truth(LimitSwitch::kXMin), after);
  }
}

// Trip positions of `approaches` slow approaches to X-min, backing out past the hysteresis each time.
std::vector<double> trip_positions(const PlantParams& p, int approaches) {
  Plant plant(p);
  std::vector<double> trips;
  const double trip = trip_point(p, LimitSwitch::kXMin);
  for (int i = 0; i < approaches; ++i) {
    if (!run_until(plant, Axis::kX, -kSlowPwm, 5.0,
                   [&] { return plant.switch_pressed_truth(LimitSwitch::kXMin); })) {
      ADD_FAILURE() << "approach " << i << " never tripped";
      break;
    }
    trips.push_back(plant.position_mm(Axis::kX));
    run_until(plant, Axis::kX, kSlowPwm, 5.0, [&] { return plant.position_mm(Axis::kX) > trip + 0.5; });
  }
  return trips;
}

TEST(PlantTravel, TwentySlowApproachesTripWithinTheRepeatabilityBand) {
  PlantParams p = with_limits();
  p.x.start_mm = -1.5;
  const std::vector<double> trips = trip_positions(p, 20);
  ASSERT_EQ(trips.size(), 20u);
  const double trip = trip_point(p, LimitSwitch::kXMin);
  double lo = trips.front();
  double hi = trips.front();
  for (const double t : trips) {
    EXPECT_NEAR(t, trip, p.switches.repeatability_mm + 0.5e-3);
    lo = std::min(lo, t);
    hi = std::max(hi, t);
  }
  EXPECT_GT(hi - lo, p.switches.repeatability_mm);  // drawn per approach, not fixed
  EXPECT_EQ(trip_positions(p, 20), trips);           // a seed reproduces the run
  p.seed = 2;
  EXPECT_NE(trip_positions(p, 20), trips);
}

TEST(PlantTravel, PowerUpOnASwitchOrAgainstAStopReadsPressedAtTimeZero) {
  for (const LimitSwitch s : kAllSwitches) {
    SCOPED_TRACE(switch_name(s));
    for (const bool at_stop : {false, true}) {
      PlantParams p = with_limits();
      const Axis axis = axis_of(s);
      axis_params(p, axis).start_mm =
          at_stop ? stop_point(p, s) : trip_point(p, s) + toward(s, 1) * 1.0;
      Plant plant(p);
      EXPECT_EQ(plant.time_s(), 0.0);
      EXPECT_TRUE(plant.switch_pressed_truth(s));
      EXPECT_TRUE(plant.limit_input(s));
      EXPECT_EQ(plant.encoder_count(axis), 0);
      for (const LimitSwitch other : kAllSwitches) {
        if (other != s) {
        EXPECT_FALSE(plant.limit_input(other)) << switch_name(other);
      }
      }
      if (at_stop) {
        plant.set_drive(axis, toward(s, kFullPwm));
        plant.advance(0.5);
        EXPECT_EQ(plant.encoder_count(axis), 0);
      }
    }
  }
}

TEST(PlantTravel, APowerUpPositionOutsideTheStopsIsRefused) {
  PlantParams p = with_limits();
  p.y.start_mm = travel_layout(p.y).max_stop_mm + 0.1;
  EXPECT_NE(plant_params_error(p).find("y.start_mm"), std::string::npos) << plant_params_error(p);
  EXPECT_THROW(Plant{p}, std::invalid_argument);
  p.limits = false;  // unbounded axes take any start
  EXPECT_EQ(plant_params_error(p), "");
}

TEST(PlantTravel, ASwitchThatNeverTriggersReadsClosedEvenAtTheStop) {
  PlantParams p = with_limits();
  p.x.start_mm = 5.0;
  ASSERT_EQ(ParamResult::kSet, set_plant_param(p, "x.min_switch_fault", 1));
  Plant plant(p);
  bool ever_high = false;
  run_until(plant, Axis::kX, -kFullPwm, 2.0, [&] {
    ever_high |= plant.limit_input(LimitSwitch::kXMin);
    return false;
  });
  EXPECT_NEAR(plant.position_mm(Axis::kX), stop_point(p, LimitSwitch::kXMin), 1e-9);
  EXPECT_TRUE(plant.switch_pressed_truth(LimitSwitch::kXMin));
  EXPECT_FALSE(ever_high);
}

TEST(PlantTravel, AStuckSwitchReadsPressedFromPowerUpWhereverTheCarriageIs) {
  PlantParams p = with_limits();
  p.y.start_mm = 200.0;
  ASSERT_EQ(ParamResult::kSet, set_plant_param(p, "y.max_switch_fault", 2));
  Plant plant(p);
  bool ever_low = !plant.limit_input(LimitSwitch::kYMax);
  run_until(plant, Axis::kY, -kFullPwm, 1.0, [&] {
    ever_low |= !plant.limit_input(LimitSwitch::kYMax);
    return false;
  });
  EXPECT_FALSE(plant.switch_pressed_truth(LimitSwitch::kYMax));
  EXPECT_FALSE(ever_low);
  EXPECT_FALSE(plant.limit_input(LimitSwitch::kYMin));
}

TEST(PlantTravel, ABrokenWireReadsPressedAndStaysSo) {
  PlantParams p = with_limits();
  p.x.start_mm = 1.0;
  Plant plant(p);
  plant.advance(0.1);
  EXPECT_FALSE(plant.limit_input(LimitSwitch::kXMin));
  plant.set_switch_fault(LimitSwitch::kXMin, SwitchFault::kBrokenWire);
  plant.advance(p.switches.bounce_ms * 1e-3);
  // Across the switch and back: pressed all the way.
  bool ever_low = false;
  run_until(plant, Axis::kX, -kFullPwm, 0.5, [&] {
    ever_low |= !plant.limit_input(LimitSwitch::kXMin);
    return false;
  });
  EXPECT_TRUE(plant.switch_pressed_truth(LimitSwitch::kXMin));
  run_until(plant, Axis::kX, kFullPwm, 1.0, [&] {
    ever_low |= !plant.limit_input(LimitSwitch::kXMin);
    return false;
  });
  EXPECT_FALSE(plant.switch_pressed_truth(LimitSwitch::kXMin));
  EXPECT_FALSE(ever_low);

  PlantParams from_power_up = with_limits();
  ASSERT_EQ(ParamResult::kSet, set_plant_param(from_power_up, "x.max_switch_fault", 3));
  EXPECT_TRUE(Plant(from_power_up).limit_input(LimitSwitch::kXMax));
}

TEST(PlantTravel, DefaultsLeaveTheAxesUnboundedWithEveryPinClosed) {
  const PlantParams p;
  EXPECT_FALSE(p.limits);
  EXPECT_EQ(p.x.travel_mm, 500.0);
  EXPECT_EQ(p.y.travel_mm, 400.0);
  EXPECT_EQ(p.x.start_mm, 0.0);
  // Further than any stop of the default layout, both ways, as the benchmark contour's 450 mm in Y.
  Plant plant(p);
  for (const int sign : {-1, +1}) {
    bool any_high = false;
    const double y0 = plant.position_mm(Axis::kY);
    plant.set_drive(Axis::kY, sign * kFullPwm);
    plant.set_drive(Axis::kX, -sign * kFullPwm);
    for (int ms = 0; ms < 25000; ++ms) {
      plant.advance(1e-3);
      for (const LimitSwitch s : kAllSwitches) any_high |= plant.limit_input(s);
    }
    EXPECT_FALSE(any_high);
    EXPECT_GT(sign * (plant.position_mm(Axis::kY) - y0), 600.0);
    EXPECT_GT(std::abs(plant.velocity_mm_s(Axis::kY)), 20.0);
  }
}

TEST(PlantTravel, TheEncoderCountsFromPowerUpWherever) {
  PlantParams p = with_limits();
  p.x.start_mm = 137.3;
  Plant plant(p);
  EXPECT_EQ(plant.encoder_count(Axis::kX), 0);
  EXPECT_DOUBLE_EQ(plant.position_mm(Axis::kX), 137.3);
  run_until(plant, Axis::kX, kFullPwm, 5.0, [&] { return plant.position_mm(Axis::kX) >= 147.3; });
  EXPECT_NEAR(plant.encoder_count(Axis::kX), 10.0 * 384, 1.0);
}

TEST(PlantTravel, NewParametersAreNamedAndRangeChecked) {
  struct Case {
    const char* name;
    double good;
    std::vector<double> bad;
  };
  const Case cases[] = {
      {"limits", 1, {-1, 0.5, 2}},
      {"seed", 12345, {-1, 1.5, 1e12}},
      {"switch.hysteresis_mm", 0.5, {-0.1, 3}},
      {"switch.bounce_ms", 5, {-1, 100}},
      {"switch.repeatability_mm", 0.01, {-0.001, 0.5}},
      {"x.travel_mm", 480, {0, -5, 20000}},
      {"y.travel_mm", 380, {0, -5}},
      {"x.min_switch_mm", -3, {0, 1, -60}},
      {"y.max_switch_past_mm", 3, {0, -1, 60}},
      {"x.stop_past_switch_mm", 4, {0, 0.1, 60}},
      {"y.min_switch_fault", 3, {-1, 4, 1.5}},
      {"x.max_switch_fault", 1, {4}},
      {"dispenser.flow_mm3_s", 25, {-1, 20000}},
      {"dispenser.open_dead_ms", 45, {-1, 2000}},
      {"dispenser.close_dead_ms", 10, {-0.5, 1001}},
      {"dispenser.lag_ms", 0, {-1, 5000}},
  };
  const std::vector<std::string> names = plant_param_names();
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    EXPECT_NE(std::find(names.begin(), names.end(), c.name), names.end());
    EXPECT_TRUE(plant_param_range(c.name).has_value());
    PlantParams p;
    EXPECT_EQ(set_plant_param(p, c.name, c.good), ParamResult::kSet);
    for (const double v : c.bad) {
      EXPECT_EQ(set_plant_param(p, c.name, v), ParamResult::kOutOfRange) << v;
    }
  }
  const std::optional<ParamRange> travel = plant_param_range("x.travel_mm");
  ASSERT_TRUE(travel.has_value());
  EXPECT_EQ(travel->min, 1.0);
  EXPECT_EQ(travel->max, 10000.0);
  EXPECT_FALSE(travel->integer);
  PlantParams p;
  ASSERT_EQ(ParamResult::kSet, set_plant_param(p, "y.travel_mm", 380));
  ASSERT_EQ(ParamResult::kSet, set_plant_param(p, "y.max_switch_fault", 2));
  ASSERT_EQ(ParamResult::kSet, set_plant_param(p, "seed", 7));
  ASSERT_EQ(ParamResult::kSet, set_plant_param(p, "limits", 1));
  EXPECT_EQ(p.y.travel_mm, 380.0);
  EXPECT_EQ(p.x.travel_mm, 500.0);
  EXPECT_EQ(p.y.max_switch_fault, SwitchFault::kStuckPressed);
  EXPECT_EQ(p.seed, 7u);
  EXPECT_TRUE(p.limits);
  EXPECT_EQ(travel_layout(p.y).max_switch_mm, 382.0);
  EXPECT_EQ(travel_layout(p.y).max_stop_mm, 388.0);
  EXPECT_EQ(travel_layout(p.y).min_stop_mm, -8.0);
}

}  // namespace
}  // namespace autoseal::sim
