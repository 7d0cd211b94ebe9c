// The core's fixed-point math at the edges of its ranges: the helpers of fixed_point.h for every
// int32_t, the servo at its largest gains and operands, and the reference over 30,000 steps of
// net travel in one direction (far past the 2^31 / (480 * 256) = 17,476 steps a Q8 position in
// int32_t could hold). Run under the sanitizers too (the asan preset), which trap any overflow.
#include <cstdint>
#include <cstdlib>
#include <limits>

#include <gtest/gtest.h>

#include "autoseal/core/fixed_point.h"
#include "autoseal/core/motion.h"
#include "rig.h"

namespace autoseal::test {
namespace {

constexpr int32_t kMin = std::numeric_limits<int32_t>::min();
constexpr int32_t kMax = std::numeric_limits<int32_t>::max();

TEST(FixedPoint, DivPow2TruncatesTowardZeroForEveryInt32) {
  const int32_t edges[] = {kMin, kMin + 1, kMin + 255, kMin + 256, -257, -256, -255, -1, 0, 1,
                           255, 256, 257, kMax - 256, kMax - 1, kMax};
  for (int32_t x : edges) {
    EXPECT_EQ(core::div_pow2<8>(x), x / 256) << x;
    EXPECT_EQ(core::div_pow2<2>(x), x / 4) << x;
    EXPECT_EQ(core::div_pow2<30>(x), x / (1 << 30)) << x;
  }
  for (int64_t x = kMin; x <= kMax; x += 65537 * 257) {
    const auto v = static_cast<int32_t>(x);
    ASSERT_EQ(core::div_pow2<8>(v), v / 256) << v;
  }
}

TEST(FixedPoint, MagnitudesAreExactOrSaturatedAtInt32Min) {
  EXPECT_EQ(core::abs32(kMin), kMax);
  EXPECT_EQ(core::abs32(kMin + 1), kMax);
  EXPECT_EQ(core::abs32(-5), 5);
  EXPECT_EQ(core::magnitude32(kMin), 2147483648u);
  EXPECT_EQ(core::magnitude32(kMax), 2147483647u);
  EXPECT_EQ(core::magnitude32(-1), 1u);
  EXPECT_TRUE(core::magnitude_exceeds(kMin, kMax));
  EXPECT_FALSE(core::magnitude_exceeds(kMax, kMax));
  EXPECT_TRUE(core::magnitude_exceeds(-25, 24));
  EXPECT_FALSE(core::magnitude_exceeds(-24, 24));
  EXPECT_FALSE(core::magnitude_exceeds(0, 0));
}

// Every gain at the top of its range (ControllerParamRange), every velocity and count at an
// int32_t edge and the error at the servo's input limit (the largest a reference gives): the
// drive saturates on the error's side and nothing overflows (UBSan would stop the test).
TEST(FixedPoint, ServoAtItsLargestGainsAndOperandsSaturatesTheRightWay) {
  core::ControllerConfig c;
  c.ff_q8 = core::ControllerParamRange::ff_q8_max;
  c.kp_q8 = core::ControllerParamRange::kp_q8_max;
  c.kd_q8 = core::ControllerParamRange::kd_q8_max;
  c.ki_q8 = core::ControllerParamRange::ki_q8_max;
  c.integral_limit_pwm = core::ControllerParamRange::integral_limit_pwm_max;
  c.friction_ff_pwm = core::ControllerParamRange::friction_ff_pwm_max;
  const int32_t limit = core::AxisServo::kErrorInputLimit;
  for (int32_t velocity : {kMin, -65536, 0, 65536, kMax}) {
    core::AxisServo servo;
    servo.reset(kMin);
    // The encoder leaps from one end of int32_t to the other in a tick (the count wraps).
    const int16_t up = servo.update(limit, velocity, kMax, c);
    EXPECT_GE(up, -core::kPwmMax);
    EXPECT_LE(up, core::kPwmMax);
    EXPECT_LE(std::abs(servo.lead_q8()), core::AxisServo::kLeadLimit);
    for (int i = 0; i < 50; ++i) servo.update(limit, 0, kMax, c);
    EXPECT_EQ(servo.update(limit, 0, kMax, c), core::kPwmMax) << velocity;
    EXPECT_EQ(servo.error_q8(), limit - servo.lead_q8()) << "the error is the smoothed reference's";
    for (int i = 0; i < 50; ++i) servo.update(-limit, velocity, kMin, c);
    EXPECT_EQ(servo.update(-limit, 0, kMin, c), -core::kPwmMax) << velocity;
  }
}

TEST(FixedPoint, ThirtyThousandStepsAcrossTheTravelArriveExactly) {
  // Twenty crossings of a 2 m travel, 1500 steps each: every segment's Q8 fraction would add up
  // to a drift, and none may.
  constexpr uint32_t kRun = 1500;
  constexpr uint32_t kSteps = 20 * kRun;
  core::ControllerConfig config;
  config.travel_x_mm = 2000;
  Rig rig(config);
  rig.job_start = {50, 100};
  const int32_t cps = config.counts_per_step();
  rig.start(0, kSteps);
  uint32_t sent = 0;
  const bool finished = rig.run_until(
      [&] {
        if (sent < kSteps && rig.controller().queue().free_space() >= kMaxCodesPerFrame) {
          const uint32_t n = std::min<uint32_t>(kMaxCodesPerFrame, kSteps - sent);
          std::vector<DirectionCode> frame;
          for (uint32_t i = sent; i < sent + n; ++i) {
            frame.push_back((i / kRun) % 2 == 0 ? DirectionCode::kEast : DirectionCode::kWest);
          }
          sent = rig.ack(rig.codes(sent, frame)).next_index;
        }
        return rig.state() != ControllerState::kRunning;
      },
      3000000);
  ASSERT_TRUE(finished);
  ASSERT_EQ(rig.state(), ControllerState::kIdle)
      << "fault " << fault_description(rig.controller().fault(), rig.controller().internal_fault())
      << " at done " << rig.controller().queue().done_index();
  EXPECT_EQ(rig.controller().queue().done_index(), kSteps);
  EXPECT_EQ(rig.controller().done_position().x, 0);
  EXPECT_EQ(rig.controller().done_position().y, 0);
  EXPECT_EQ(rig.controller().reference_x_counts(), 0);
  EXPECT_EQ(rig.controller().reference_y_counts(), 0);
  // The last code lands within half the tolerance, nearly at rest.
  EXPECT_NEAR(rig.controller().measured_x(), 0, config.tolerance_counts / 2);
  EXPECT_NEAR(rig.controller().measured_y(), 0, config.tolerance_counts / 2);
  EXPECT_NEAR(rig.machine.plant().position_mm(sim::Axis::kX), 50 * 1.25, 0.1);
  (void)cps;
}

}  // namespace
}  // namespace autoseal::test
