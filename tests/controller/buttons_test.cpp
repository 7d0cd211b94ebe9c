// The operator buttons (raw pins, debounced by the core): feed hold pauses a job with
// HoldReason::kOperator, cycle start resumes it, abort ends it with JobEnd::kOperatorAbort and
// also stops a travel move; every debounced change is reported in STATUS; a press shorter than
// the debounce time does nothing.
#include <gtest/gtest.h>

#include "rig.h"

namespace autoseal::test {
namespace {

using D = DirectionCode;

// Holds a button for `ms`, then releases it for as long.
void press(Rig& rig, uint8_t button, uint32_t ms = 60) {
  rig.machine.set_buttons(button);
  rig.run_until([] { return false; }, ms);
  rig.machine.set_buttons(0);
  rig.run_until([] { return false; }, ms);
}

TEST(Buttons, FeedHoldPausesCycleStartResumesAbortEndsTheJob) {
  Rig rig;
  rig.start(0, 200);
  rig.codes(0, std::vector<D>(200, D::kNorth));
  rig.run_until([] { return false; }, 300);
  ASSERT_EQ(rig.state(), ControllerState::kRunning);
  rig.replies.clear();
  press(rig, core::kButtonFeedHold);
  ASSERT_TRUE(rig.run_until([&] { return rig.state() == ControllerState::kHold; }, 1000));
  EXPECT_EQ(rig.controller().hold_reason(), HoldReason::kOperator);
  rig.step(2);
  StatusMsg s{};
  bool saw_input = false, saw_hold = false;
  while (rig.pop(&s)) {
    saw_input |= (s.inputs & kInputFeedHold) != 0;
    saw_hold |= s.state == ControllerState::kHold && s.hold_reason == HoldReason::kOperator;
  }
  EXPECT_TRUE(saw_input) << "the press was reported";
  EXPECT_TRUE(saw_hold);
  const uint32_t held = rig.controller().queue().done_index();
  rig.run_until([] { return false; }, 500);
  EXPECT_EQ(rig.controller().queue().done_index(), held);
  press(rig, core::kButtonCycleStart);
  EXPECT_EQ(rig.state(), ControllerState::kRunning);
  rig.run_until([] { return false; }, 300);
  EXPECT_GT(rig.controller().queue().done_index(), held);
  rig.machine.set_buttons(core::kButtonAbort);
  ASSERT_TRUE(rig.run_until([&] { return rig.state() == ControllerState::kIdle; }, 100));
  rig.step(1);
  EXPECT_EQ(rig.machine.last_command().drive_x, 0);
  EXPECT_EQ(rig.machine.last_command().drive_y, 0);
  EXPECT_EQ(rig.controller().job_end(), JobEnd::kOperatorAbort);
  EXPECT_EQ(rig.controller().status().inputs & kInputAbort, kInputAbort);
  EXPECT_EQ(rig.controller().queue().used(), 0u);
}

TEST(Buttons, ABounceShorterThanTheDebounceDoesNothing) {
  Rig rig;
  rig.start(0, 100);
  rig.codes(0, std::vector<D>(100, D::kNorth));
  rig.run_until([] { return false; }, 200);
  for (int i = 0; i < 20; ++i) {  // chatter: 5 ms on, 5 ms off
    rig.machine.set_buttons(i % 2 == 0 ? core::kButtonFeedHold : 0);
    rig.step(5);
  }
  rig.machine.set_buttons(0);
  rig.run_until([] { return false; }, 100);
  EXPECT_EQ(rig.state(), ControllerState::kRunning);
  EXPECT_EQ(rig.controller().buttons(), 0);
  // Held long enough: it counts.
  rig.machine.set_buttons(core::kButtonFeedHold);
  rig.step(rig.controller().config().button_debounce_ms + 2);
  EXPECT_EQ(rig.state(), ControllerState::kStopping);
}

TEST(Buttons, AbortStopsAHomingAndAMove) {
  const core::ControllerConfig config;
  Rig rig(config, machine_plant(config, 200.0, 200.0));
  rig.send(HomeMsg{kHomeX | kHomeY});
  rig.run_until([] { return false; }, 500);
  ASSERT_EQ(rig.state(), ControllerState::kHoming);
  rig.machine.set_buttons(core::kButtonAbort);
  ASSERT_TRUE(rig.run_until([&] { return rig.state() == ControllerState::kIdle; }, 100));
  EXPECT_FALSE(rig.controller().homed());
  rig.machine.set_buttons(0);
  rig.run_until([] { return false; }, 100);
  ASSERT_TRUE(rig.home());
  rig.send(MoveToMsg{100000, 100000, 0});
  rig.run_until([] { return false; }, 500);
  ASSERT_EQ(rig.state(), ControllerState::kMoving);
  press(rig, core::kButtonAbort);
  EXPECT_EQ(rig.state(), ControllerState::kIdle);
  EXPECT_EQ(rig.machine.last_command().drive_x, 0);
  EXPECT_EQ(rig.controller().job_end(), JobEnd::kNone) << "no job ended";
  EXPECT_EQ(rig.controller().status().hold_reason, HoldReason::kNone) << "not a link loss";
}

}  // namespace
}  // namespace autoseal::test
