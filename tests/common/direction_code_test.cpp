// The direction-code table against ../shared/notes/domain.md, the paper's worked example, and the
// Table 1 erratum.
#include "autoseal/direction_code.h"

#include <gtest/gtest.h>

#include <utility>
#include <vector>

namespace autoseal {
namespace {

struct Expected {
  int code;
  int dx;
  int dy;
  MotorCommand x;
  MotorCommand y;
  const char* compass;
};

constexpr MotorCommand F = MotorCommand::kForward;
constexpr MotorCommand R = MotorCommand::kReverse;
constexpr MotorCommand O = MotorCommand::kOff;

// Copied by hand from the domain note's table.
const Expected kDomainNote[] = {
    {0, 0, 0, O, O, "--"}, {1, -1, 1, R, F, "NW"}, {2, 0, 1, O, F, "N"},
    {3, 1, 1, F, F, "NE"}, {4, 1, 0, F, O, "E"},   {5, 1, -1, F, R, "SE"},
    {6, 0, -1, O, R, "S"}, {7, -1, -1, R, R, "SW"}, {8, -1, 0, R, O, "W"},
};

TEST(DirectionCode, EveryEntryMatchesTheDomainNote) {
  for (const Expected& e : kDomainNote) {
    SCOPED_TRACE(e.code);
    const DirectionCode code = direction_code_from_value(static_cast<uint8_t>(e.code));
    EXPECT_EQ(delta_of(code).dx, e.dx);
    EXPECT_EQ(delta_of(code).dy, e.dy);
    EXPECT_EQ(motor_x_of(code), e.x);
    EXPECT_EQ(motor_y_of(code), e.y);
    EXPECT_STREQ(entry_of(code).compass, e.compass);
    DirectionCode back = DirectionCode::kStop;
    ASSERT_TRUE(code_for_delta(e.dx, e.dy, &back));
    EXPECT_EQ(to_value(back), e.code);
  }
}

TEST(DirectionCode, MotorCommandsAreTheSignOfTheDelta) {
  for (uint8_t v = 0; v < kDirectionCodeCount; ++v) {
    const DirectionCode code = direction_code_from_value(v);
    EXPECT_EQ(static_cast<int>(motor_x_of(code)), delta_of(code).dx);
    EXPECT_EQ(static_cast<int>(motor_y_of(code)), delta_of(code).dy);
  }
}

TEST(DirectionCode, CodesRunClockwiseFromNorthWest) {
  // Each code 1..8 is the previous one turned 45 degrees clockwise.
  for (uint8_t v = 1; v < 8; ++v) {
    const StepDelta a = delta_of(direction_code_from_value(v));
    const StepDelta b = delta_of(direction_code_from_value(static_cast<uint8_t>(v + 1)));
    const int cross = a.dx * b.dy - a.dy * b.dx;  // negative: a clockwise turn (Y up)
    EXPECT_LT(cross, 0) << "code " << int(v) << " -> " << int(v + 1);
  }
}

TEST(DirectionCode, ErratumFourIsPlusXAndEightIsMinusX) {
  // The paper's Table 1 gives dX = -1, dY = 0 -> 4; Table 2 and the worked example say 4 = +X.
  DirectionCode code = DirectionCode::kStop;
  ASSERT_TRUE(code_for_delta(1, 0, &code));
  EXPECT_EQ(code, DirectionCode::kEast);
  EXPECT_EQ(to_value(code), 4);
  ASSERT_TRUE(code_for_delta(-1, 0, &code));
  EXPECT_EQ(to_value(code), 8);
  EXPECT_EQ(motor_x_of(DirectionCode::kEast), MotorCommand::kForward);
  EXPECT_EQ(motor_x_of(DirectionCode::kWest), MotorCommand::kReverse);
}

TEST(DirectionCode, PaperWorkedExampleSectionIIE) {
  // Pixel coordinates (row index grows downwards) and the codes the paper gives for them.
  const std::vector<std::pair<int, int>> head = {{2, 7}, {3, 6}, {4, 5}, {4, 4}, {5, 3}, {6, 3}};
  const std::vector<int> head_codes = {3, 3, 2, 3, 4};
  for (size_t i = 0; i + 1 < head.size(); ++i) {
    DirectionCode code = DirectionCode::kStop;
    ASSERT_TRUE(code_for_pixel_step(head[i].first, head[i].second, head[i + 1].first,
                                    head[i + 1].second, &code));
    EXPECT_EQ(to_value(code), head_codes[i]) << "step " << i;
  }
  // The tail: ... (4,12) 3,12 ; 3,11 ; 3,10 ; 2,9 ; 2,8 and the closing move back to 2,7.
  const std::vector<std::pair<int, int>> tail = {{4, 12}, {3, 12}, {3, 11}, {3, 10},
                                                 {2, 9},  {2, 8},  {2, 7}};
  const std::vector<int> tail_codes = {8, 2, 2, 1, 2, 2};
  for (size_t i = 0; i + 1 < tail.size(); ++i) {
    DirectionCode code = DirectionCode::kStop;
    ASSERT_TRUE(code_for_pixel_step(tail[i].first, tail[i].second, tail[i + 1].first,
                                    tail[i + 1].second, &code));
    EXPECT_EQ(to_value(code), tail_codes[i]) << "tail step " << i;
  }
}

TEST(DirectionCode, RejectsMovesLongerThanOneStep) {
  DirectionCode code = DirectionCode::kNorth;
  EXPECT_FALSE(code_for_delta(2, 0, &code));
  EXPECT_FALSE(code_for_delta(0, -2, &code));
  EXPECT_FALSE(code_for_delta(-3, 5, &code));
  EXPECT_EQ(code, DirectionCode::kNorth);  // untouched
  ASSERT_TRUE(code_for_delta(0, 0, &code));
  EXPECT_EQ(code, DirectionCode::kStop);
}

TEST(DirectionCode, ValueRange) {
  for (int v = 0; v < 256; ++v) {
    EXPECT_EQ(is_direction_code(static_cast<uint8_t>(v)), v <= 8) << v;
  }
}

static_assert(to_value(DirectionCode::kSouthWest) == 7, "table is constexpr");
static_assert(delta_of(DirectionCode::kNorthEast).dx == 1, "table is constexpr");

}  // namespace
}  // namespace autoseal
