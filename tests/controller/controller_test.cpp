// Core unit tests on the simulated board: protocol answers, every state transition, exactly-once
// queueing, safety (watchdog, stall, following error, e-stop), and motion accuracy.
#include <cmath>
#include <cstdlib>
#include <cstring>

#include <gtest/gtest.h>

#include "autoseal/core/code_queue.h"
#include "autoseal/core/spsc_ring.h"
#include "autoseal/sim/reference_paths.h"
#include "rig.h"

namespace autoseal::test {
namespace {

using D = DirectionCode;
constexpr int32_t kCps = 480;
constexpr int32_t kTol = 24;

std::vector<D> repeat(D code, size_t n) { return std::vector<D>(n, code); }

// --- building blocks ----------------------------------------------------------------------

TEST(SpscRing, HoldsSizeMinusOneAndKeepsOrder) {
  core::SpscRing<8> ring;
  for (uint8_t i = 0; i < 7; ++i) EXPECT_TRUE(ring.push(i));
  EXPECT_FALSE(ring.push(99));
  EXPECT_EQ(ring.size(), 7u);
  uint8_t b = 0;
  for (uint8_t i = 0; i < 7; ++i) {
    ASSERT_TRUE(ring.pop(&b));
    EXPECT_EQ(b, i);
  }
  EXPECT_FALSE(ring.pop(&b));
  for (int round = 0; round < 100; ++round) {  // wraps many times
    EXPECT_TRUE(ring.push(static_cast<uint8_t>(round)));
    ASSERT_TRUE(ring.pop(&b));
    EXPECT_EQ(b, static_cast<uint8_t>(round));
  }
}

TEST(SpscRing, ARunGoesInWholeAcrossTheWrapOrNotAtAll) {
  core::SpscRing<8> ring;
  const uint8_t run[5] = {10, 11, 12, 13, 14};
  uint8_t b = 0;
  for (int i = 0; i < 5; ++i) {  // head and tail at 5: the next run of 5 wraps
    ASSERT_TRUE(ring.push(0));
    ASSERT_TRUE(ring.pop(&b));
  }
  ASSERT_TRUE(ring.push(run, 5));
  EXPECT_EQ(ring.size(), 5u);
  EXPECT_FALSE(ring.push(run, 3));  // 2 free: nothing goes in
  EXPECT_EQ(ring.size(), 5u);
  EXPECT_TRUE(ring.push(run, 2));
  EXPECT_EQ(ring.free_space(), 0u);
  const uint8_t expected_order[7] = {10, 11, 12, 13, 14, 10, 11};
  for (uint8_t expected : expected_order) {
    ASSERT_TRUE(ring.pop(&b));
    EXPECT_EQ(b, expected);
  }
  EXPECT_FALSE(ring.pop(&b));
}

TEST(CodeQueue, NibblePackedByAbsoluteIndex) {
  core::CodeQueueStorage storage{};
  core::CodeQueue q(storage);
  q.reset(1001);  // odd first index: slots start in a low nibble
  for (uint32_t i = 0; i < core::CodeQueue::kCapacity; ++i) {
    ASSERT_TRUE(q.push(direction_code_from_value(static_cast<uint8_t>(i % 9))));
  }
  EXPECT_FALSE(q.push(D::kEast));
  EXPECT_EQ(q.free_space(), 0u);
  for (uint32_t i = 0; i < core::CodeQueue::kCapacity; ++i) {
    EXPECT_EQ(to_value(q.at(1001 + i)), i % 9);
  }
  ASSERT_TRUE(q.pop());
  EXPECT_TRUE(q.push(D::kWest));
  EXPECT_EQ(q.at(1001 + core::CodeQueue::kCapacity), D::kWest);
  EXPECT_EQ(to_value(q.at(1002)), 1u);  // its neighbour nibble survived
}

// --- boot and the endpoint ----------------------------------------------------------------

TEST(Endpoint, BootSendsHelloWithMotorsOffAndIdle) {
  Rig rig;
  HelloMsg hello{};
  ASSERT_TRUE(rig.pop(&hello));
  EXPECT_NE(hello.session_id, 0u);
  EXPECT_EQ(hello.queue_capacity, core::CodeQueue::kCapacity);
  EXPECT_EQ(hello.counts_per_step, 480);
  EXPECT_EQ(hello.step_um, 1250);
  EXPECT_EQ(hello.max_codes_per_frame, kMaxCodesPerFrame);
  EXPECT_EQ(hello.reset_cause, ResetCause::kSimulated);
  EXPECT_EQ(rig.state(), ControllerState::kIdle);
  EXPECT_EQ(rig.machine.last_command().drive_x, 0);
  EXPECT_EQ(rig.machine.last_command().drive_y, 0);
  EXPECT_FALSE(rig.machine.last_command().valve);

  rig.machine.reset(ResetCause::kSimulated);
  rig.step(2);
  HelloMsg again{};
  ASSERT_TRUE(rig.pop(&again));
  EXPECT_NE(again.session_id, hello.session_id);
}

TEST(Endpoint, ConnectGetsHelloInAnyState) {
  Rig rig;
  rig.replies.clear();
  rig.send(ConnectMsg{});
  HelloMsg h{};
  EXPECT_TRUE(rig.pop(&h));
  rig.start(0, 10);
  rig.send(ConnectMsg{});
  EXPECT_TRUE(rig.pop(&h));
  EXPECT_EQ(rig.state(), ControllerState::kRunning);
}

TEST(Endpoint, GetStatusAnswersStatus) {
  Rig rig;
  rig.send(GetStatusMsg{});
  StatusMsg s{};
  ASSERT_TRUE(rig.pop(&s));
  EXPECT_EQ(s.state, ControllerState::kIdle);
  EXPECT_EQ(s.session_id, rig.controller().session_id());
}

TEST(Endpoint, UnknownAndControllerTypesAreRefused) {
  Rig rig;
  for (uint8_t type : {uint8_t{0x81}, uint8_t{0x84}, uint8_t{0x20}, uint8_t{0x00}}) {
    const uint8_t seq = rig.send_raw(type, {});
    EXPECT_EQ(rig.nak(seq).reason, NakReason::kUnknownType) << int(type);
  }
}

TEST(Endpoint, BadLengthAndBadFieldAreRefused) {
  Rig rig;
  uint8_t seq = rig.send_raw(static_cast<uint8_t>(MessageType::kPause), {1});
  EXPECT_EQ(rig.nak(seq).reason, NakReason::kBadLength);
  seq = rig.send_raw(static_cast<uint8_t>(MessageType::kStart), {0, 0, 0});
  EXPECT_EQ(rig.nak(seq).reason, NakReason::kBadLength);
  seq = rig.send_raw(static_cast<uint8_t>(MessageType::kStart),
                     {5, 0, 0, 0, 5, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0});  // end == first
  EXPECT_EQ(rig.nak(seq).reason, NakReason::kBadField);
  EXPECT_EQ(rig.state(), ControllerState::kIdle);
  rig.start(0, 100);
  seq = rig.send_raw(static_cast<uint8_t>(MessageType::kCodes), {0, 0, 0, 0, 2, 0x49});  // nibble 9
  EXPECT_EQ(rig.nak(seq).reason, NakReason::kBadField);
  EXPECT_EQ(rig.controller().queue().next_index(), 0u);
}

TEST(Endpoint, CorruptFramesAreNakedAtMostOncePer50ms) {
  Rig rig;
  rig.replies.clear();
  for (int i = 0; i < 10; ++i) rig.send_bytes({0x05, 0x11, 0x22, 0x33, 0x44, 0x00});  // bad CRC
  EXPECT_EQ(rig.count(MessageType::kNak), 1u);
  NakMsg n{};
  ASSERT_TRUE(rig.pop(&n));
  EXPECT_EQ(n.reason, NakReason::kCorruptFrame);
  EXPECT_EQ(n.rejected_seq, 0);
  EXPECT_EQ(rig.controller().link().crc_errors + rig.controller().link().framing_errors, 10u);
  rig.step(50);
  rig.send_bytes({0x05, 0x11, 0x22, 0x33, 0x44, 0x00});
  EXPECT_EQ(rig.count(MessageType::kNak), 1u);
  // A valid frame right after garbage without a delimiter in between is lost, the next is fine.
  const uint8_t seq = rig.send(HeartbeatMsg{});
  EXPECT_EQ(rig.ack(seq).acked_seq, seq);
}

TEST(Endpoint, HeartbeatIsAcked) {
  Rig rig;
  const uint8_t seq = rig.send(HeartbeatMsg{});
  const AckMsg a = rig.ack(seq);
  EXPECT_EQ(a.state, ControllerState::kIdle);
  EXPECT_EQ(a.credit, core::CodeQueue::kCapacity);
}

// --- states -------------------------------------------------------------------------------

// The valve closes on the tick the brake starts, not when the carriage comes to rest: sealant
// laid while the carriage slows is a blob.
TEST(Valve, ClosesOnTheTickAPauseOrALostLinkStartsTheBrake) {
  for (const bool link_lost : {false, true}) {
    SCOPED_TRACE(link_lost ? "lost link" : "PAUSE");
    Rig rig;
    rig.start(0, 40);
    rig.codes(0, repeat(D::kEast, 40));
    ASSERT_TRUE(rig.run_until([&] { return rig.machine.last_command().valve; }, 1000, true));
    rig.run_until([] { return false; }, 200, true);
    ASSERT_TRUE(rig.machine.last_command().valve) << "open while the job runs";
    if (link_lost) {
      ASSERT_TRUE(rig.run_until([&] { return rig.state() == ControllerState::kStopping; }, 1000, false));
    } else {
      EXPECT_EQ(rig.ack(rig.send(PauseMsg{})).state, ControllerState::kStopping);
      rig.step(1);
    }
    ASSERT_TRUE(rig.controller().reference_moving()) << "still braking";
    EXPECT_FALSE(rig.machine.last_command().valve);
    ASSERT_TRUE(rig.run_until([&] {
      EXPECT_FALSE(rig.machine.last_command().valve) << "closed throughout the brake";
      return rig.state() == ControllerState::kHold;
    }, 1000, false));
    EXPECT_EQ(rig.ack(rig.send(ResumeMsg{})).state, ControllerState::kRunning);
    EXPECT_TRUE(rig.run_until([&] { return rig.machine.last_command().valve; }, 1000, true))
        << "open again once the reference moves after RESUME";
  }
}

TEST(States, StartOnlyFromIdleAndDuplicatesAreReacked) {
  Rig rig;
  const uint8_t seq = rig.start(10, 20);
  AckMsg a = rig.ack(seq);
  EXPECT_EQ(a.state, ControllerState::kRunning);
  EXPECT_EQ(a.next_index, 10u);
  EXPECT_EQ(a.done_index, 10u);
  rig.send(rig.start_msg(10, 20), seq);  // retransmission: same seq
  EXPECT_EQ(rig.ack(seq).state, ControllerState::kRunning);
  EXPECT_EQ(rig.controller().link().duplicates, 1u);
  const uint8_t other = rig.start(0, 5);
  EXPECT_EQ(rig.nak(other).reason, NakReason::kBadState);
}

TEST(States, PauseStopsIntoHoldAndResumeFinishesTheJob) {
  Rig rig;
  rig.start(0, 20);
  rig.codes(0, repeat(D::kEast, 20));
  rig.step(150);  // moving
  ASSERT_TRUE(rig.controller().reference_moving());
  rig.replies.clear();
  const uint8_t p = rig.send(PauseMsg{});
  EXPECT_EQ(rig.ack(p).state, ControllerState::kStopping);
  ASSERT_TRUE(rig.run_until([&] { return rig.state() == ControllerState::kHold; }, 500));
  EXPECT_EQ(rig.controller().hold_reason(), HoldReason::kHostPause);
  rig.step(2);  // the STATUS crosses the wire
  StatusMsg s{};
  bool saw_hold = false;
  while (rig.pop(&s)) saw_hold |= s.state == ControllerState::kHold && s.hold_reason == HoldReason::kHostPause;
  EXPECT_TRUE(saw_hold) << "no unsolicited STATUS for HOLD";
  // HOLD comes once the reference has stopped and the carriage is slower than the settle speed;
  // the servo then closes the last counts of its smoothed reference's lead (AxisServo).
  rig.step(100);
  const int32_t held = rig.controller().measured_x();
  const uint32_t done = rig.controller().queue().done_index();
  rig.run_until([] { return false; }, 1000);
  EXPECT_NEAR(rig.controller().measured_x(), held, 3) << "position held";
  EXPECT_EQ(rig.controller().queue().done_index(), done);
  EXPECT_FALSE(rig.machine.last_command().valve);
  // No-ops are acknowledged.
  const uint8_t again = rig.send(PauseMsg{});
  EXPECT_EQ(rig.ack(again).state, ControllerState::kHold);
  const uint8_t r = rig.send(ResumeMsg{});
  EXPECT_EQ(rig.ack(r).state, ControllerState::kRunning);
  const uint8_t r2 = rig.send(ResumeMsg{});
  EXPECT_EQ(rig.ack(r2).state, ControllerState::kRunning);
  ASSERT_TRUE(rig.run_until([&] { return rig.state() == ControllerState::kIdle; }, 5000));
  EXPECT_EQ(rig.controller().queue().done_index(), 20u);
  EXPECT_NEAR(rig.controller().measured_x(), 20 * kCps, kTol);
}

TEST(States, PauseAndResumeAreRefusedInIdleAndFault) {
  Rig rig;
  EXPECT_EQ(rig.nak(rig.send(PauseMsg{})).reason, NakReason::kBadState);
  EXPECT_EQ(rig.nak(rig.send(ResumeMsg{})).reason, NakReason::kBadState);
  rig.machine.set_estop(true);
  rig.step();
  ASSERT_EQ(rig.state(), ControllerState::kFault);
  EXPECT_EQ(rig.nak(rig.send(PauseMsg{})).reason, NakReason::kBadState);
  EXPECT_EQ(rig.nak(rig.send(ResumeMsg{})).reason, NakReason::kBadState);
}

TEST(States, AbortMidMoveCutsTheMotorsAtOnceAndClearsTheQueue) {
  Rig rig;
  rig.start(0, 100);
  rig.codes(0, repeat(D::kNorthEast, 100));
  rig.step(200);
  ASSERT_NE(rig.machine.last_command().drive_x, 0);
  rig.machine.host_write([] {
    uint8_t wire[kMaxWireFrameSize];
    const size_t n = encode_message(AbortMsg{}, 200, wire, sizeof wire);
    return std::vector<uint8_t>(wire, wire + n);
  }());
  rig.step(1);  // the frame arrives and is handled within one period
  EXPECT_EQ(rig.state(), ControllerState::kIdle);
  rig.step(1);
  EXPECT_EQ(rig.machine.last_command().drive_x, 0);
  EXPECT_EQ(rig.machine.last_command().drive_y, 0);
  EXPECT_EQ(rig.ack(200).state, ControllerState::kIdle);
  EXPECT_EQ(rig.controller().queue().used(), 0u);
  EXPECT_EQ(rig.controller().queue().next_index(), rig.controller().queue().done_index());
  // The queue is gone: CODES now need a new START.
  EXPECT_EQ(rig.nak(rig.codes(50, {D::kEast})).reason, NakReason::kBadState);
}

TEST(States, AbortInFaultStaysFault) {
  Rig rig;
  rig.machine.set_estop(true);
  rig.step();
  EXPECT_EQ(rig.ack(rig.send(AbortMsg{})).state, ControllerState::kFault);
}

TEST(States, ClearFaultNeedsTheCauseGone) {
  Rig rig;
  EXPECT_EQ(rig.ack(rig.send(ClearFaultMsg{})).state, ControllerState::kIdle);  // no-op
  rig.start(0, 50);
  rig.codes(0, repeat(D::kEast, 50));
  rig.step(100);
  rig.machine.set_estop(true);
  rig.step();
  ASSERT_EQ(rig.state(), ControllerState::kFault);
  EXPECT_EQ(rig.nak(rig.send(ClearFaultMsg{})).reason, NakReason::kBadState);
  rig.machine.set_estop(false);
  rig.step();
  EXPECT_EQ(rig.state(), ControllerState::kFault) << "a fault latches";
  EXPECT_EQ(rig.ack(rig.send(ClearFaultMsg{})).state, ControllerState::kIdle);
  EXPECT_EQ(rig.controller().fault(), FaultCode::kNone);
  EXPECT_EQ(rig.controller().queue().used(), 0u);
}

TEST(States, JobCompletionGoesIdleWithMotorsOffAndReportsIt) {
  Rig rig;
  rig.start(0, 3);
  rig.replies.clear();
  rig.codes(0, {D::kEast, D::kNorth, D::kWest});
  ASSERT_TRUE(rig.run_until([&] { return rig.state() == ControllerState::kIdle; }, 3000));
  rig.step(2);
  EXPECT_EQ(rig.machine.last_command().drive_x, 0);
  StatusMsg s{};
  bool reported = false;
  while (rig.pop(&s)) reported |= s.state == ControllerState::kIdle && s.done_index == 3;
  EXPECT_TRUE(reported);
  EXPECT_EQ(rig.controller().done_position().x, 0);
  EXPECT_EQ(rig.controller().done_position().y, 1);
}

// --- exactly-once queueing ----------------------------------------------------------------

TEST(Queueing, DuplicatesGapsOverlapsAndOverflow) {
  Rig rig;
  EXPECT_EQ(rig.nak(rig.codes(0, {D::kEast})).reason, NakReason::kBadState);  // before START
  rig.start(0, 2000);
  AckMsg a = rig.ack(rig.codes(0, repeat(D::kEast, 100)));
  EXPECT_EQ(a.next_index, 100u);
  EXPECT_EQ(a.credit, core::CodeQueue::kCapacity - 100);
  // Entirely held: a duplicate, acknowledged and ignored.
  a = rig.ack(rig.codes(50, repeat(D::kWest, 50)));
  EXPECT_EQ(a.next_index, 100u);
  EXPECT_EQ(rig.controller().queue().at(60), D::kEast);
  // A gap: refused, next_index tells the host where to go back to.
  NakMsg n = rig.nak(rig.codes(101, repeat(D::kEast, 10)));
  EXPECT_EQ(n.reason, NakReason::kGap);
  EXPECT_EQ(n.next_index, 100u);
  // Overlap: the held prefix is skipped, the rest queued.
  std::vector<D> overlap = repeat(D::kEast, 90);
  overlap.insert(overlap.end(), 10, D::kNorth);  // indices 90..99 held (E), 100..109 new (N)
  a = rig.ack(rig.codes(10, overlap));
  EXPECT_EQ(a.next_index, 110u);
  EXPECT_EQ(rig.controller().queue().at(99), D::kEast);
  EXPECT_EQ(rig.controller().queue().at(100), D::kNorth);
  // Fill up: the frame that does not fit is queued up to the free space, never beyond.
  uint32_t next = 110;
  while (true) {
    a = rig.ack(rig.codes(next, repeat(D::kSouth, kMaxCodesPerFrame)));
    if (a.next_index - next < kMaxCodesPerFrame) break;
    next = a.next_index;
  }
  const auto& q = rig.controller().queue();
  EXPECT_EQ(a.credit, 0u);
  EXPECT_EQ(q.used(), core::CodeQueue::kCapacity);
  EXPECT_EQ(a.next_index, q.done_index() + core::CodeQueue::kCapacity);
  n = rig.nak(rig.codes(a.next_index, repeat(D::kSouth, 4)));
  EXPECT_EQ(n.reason, NakReason::kQueueFull);
  // Beyond the job's end.
  EXPECT_EQ(rig.nak(rig.codes(1999, {D::kEast, D::kEast})).reason, NakReason::kBadField);
}

TEST(Queueing, EveryCodeExecutesExactlyOnceDespiteResends) {
  Rig rig;
  std::vector<uint32_t> executed;
  rig.machine.set_code_done([&](const core::CodeDone& d) { executed.push_back(d.index); });
  const auto codes = sim::closed_contour(96);
  rig.start(0, 96);
  // Every chunk sent twice, overlapping chunks, and one out of order (a gap).
  rig.codes(0, {codes.begin(), codes.begin() + 40});
  rig.codes(0, {codes.begin(), codes.begin() + 40});
  rig.codes(60, {codes.begin() + 60, codes.end()});  // gap: refused
  rig.codes(30, {codes.begin() + 30, codes.begin() + 70});
  rig.codes(30, {codes.begin() + 30, codes.begin() + 70});
  rig.codes(65, {codes.begin() + 65, codes.end()});
  ASSERT_TRUE(rig.run_until([&] { return rig.state() == ControllerState::kIdle; }, 20000));
  ASSERT_EQ(executed.size(), 96u);
  for (uint32_t i = 0; i < 96; ++i) EXPECT_EQ(executed[i], i);
  EXPECT_GE(rig.controller().link().duplicates, 3u);
}

TEST(Queueing, UnderrunIsCountedOncePerDrySpellAndIsNotAFault) {
  Rig rig;
  rig.start(0, 30);
  rig.codes(0, repeat(D::kEast, 10));
  ASSERT_TRUE(rig.run_until([&] { return rig.controller().queue().empty(); }, 3000));
  rig.run_until([] { return false; }, 500);
  EXPECT_EQ(rig.controller().underruns(), 1u);
  EXPECT_EQ(rig.state(), ControllerState::kRunning);
  rig.codes(10, repeat(D::kEast, 10));
  ASSERT_TRUE(rig.run_until([&] { return rig.controller().queue().empty(); }, 3000));
  rig.run_until([] { return false; }, 300);
  EXPECT_EQ(rig.controller().underruns(), 2u);
  rig.codes(20, repeat(D::kEast, 10));
  ASSERT_TRUE(rig.run_until([&] { return rig.state() == ControllerState::kIdle; }, 3000));
  EXPECT_EQ(rig.controller().underruns(), 2u);
  EXPECT_NEAR(rig.controller().measured_x(), 30 * kCps, kTol);
}

// --- safety -------------------------------------------------------------------------------

TEST(Safety, LinkLossStopsIntoHoldAndResumeContinues) {
  Rig rig;
  rig.start(0, 40);
  rig.codes(0, repeat(D::kEast, 40));
  rig.run_until([] { return false; }, 400, /*heartbeats=*/true);
  EXPECT_EQ(rig.state(), ControllerState::kRunning) << "heartbeats keep it running";
  rig.run_until([] { return false; }, 450, /*heartbeats=*/false);
  EXPECT_EQ(rig.state(), ControllerState::kRunning) << "not before 500 ms";
  ASSERT_TRUE(rig.run_until([&] { return rig.state() == ControllerState::kHold; }, 1000, false));
  EXPECT_EQ(rig.controller().hold_reason(), HoldReason::kLinkLost);
  EXPECT_EQ(rig.controller().status().hold_reason, HoldReason::kLinkLost);
  EXPECT_EQ(rig.ack(rig.send(ResumeMsg{})).state, ControllerState::kRunning);
  ASSERT_TRUE(rig.run_until([&] { return rig.state() == ControllerState::kIdle; }, 10000));
  EXPECT_EQ(rig.controller().queue().done_index(), 40u);
}

TEST(Safety, EstopCutsTheMotorsWithinOneControlPeriod) {
  Rig rig;
  rig.start(0, 50);
  rig.codes(0, repeat(D::kSouthWest, 50));
  rig.step(300);
  ASSERT_NE(rig.machine.last_command().drive_x, 0);
  rig.machine.set_estop(true);
  rig.step(1);
  EXPECT_EQ(rig.machine.last_command().drive_x, 0);
  EXPECT_EQ(rig.machine.last_command().drive_y, 0);
  EXPECT_FALSE(rig.machine.last_command().valve);
  EXPECT_EQ(rig.state(), ControllerState::kFault);
  EXPECT_EQ(rig.controller().fault(), FaultCode::kEmergencyStop);
  rig.step(2);
  StatusMsg s{};
  bool reported = false;
  while (rig.pop(&s)) reported |= s.state == ControllerState::kFault && s.fault == FaultCode::kEmergencyStop;
  EXPECT_TRUE(reported);
  EXPECT_EQ(rig.nak(rig.codes(50 - 1, {D::kEast})).reason, NakReason::kBadState);
}

TEST(Safety, StalledAxisFaults) {
  Rig rig;
  rig.prepare_job();
  rig.machine.plant().set_jammed(sim::Axis::kY, true);
  rig.start(0, 10);
  rig.codes(0, repeat(D::kNorth, 10));
  ASSERT_TRUE(rig.run_until([&] { return rig.state() == ControllerState::kFault; }, 2000));
  EXPECT_EQ(rig.controller().fault(), FaultCode::kStallY);
  rig.step();
  EXPECT_EQ(rig.machine.last_command().drive_y, 0);
}

TEST(Safety, FollowingErrorFaults) {
  core::ControllerConfig config;
  config.stall_ms = 60000;  // let the following error trip first
  Rig rig(config);
  rig.prepare_job();
  rig.machine.plant().set_jammed(sim::Axis::kX, true);  // it cannot keep up with the profile
  rig.start(0, 30);
  rig.codes(0, repeat(D::kEast, 30));
  ASSERT_TRUE(rig.run_until([&] { return rig.state() == ControllerState::kFault; }, 5000));
  EXPECT_EQ(rig.controller().fault(), FaultCode::kFollowingErrorX);
  EXPECT_EQ(rig.machine.last_command().drive_x, 0);
}

// --- motion -------------------------------------------------------------------------------

class EachCode : public ::testing::TestWithParam<int> {};

TEST_P(EachCode, MovesThePlantExactlyOneStepOnTheRightAxes) {
  Rig rig;
  rig.prepare_job();
  const D code = direction_code_from_value(static_cast<uint8_t>(GetParam()));
  const int32_t x0 = rig.machine.plant().encoder_count(sim::Axis::kX);
  const int32_t y0 = rig.machine.plant().encoder_count(sim::Axis::kY);
  rig.start(0, 1);
  rig.codes(0, {code});
  ASSERT_TRUE(rig.run_until([&] { return rig.state() == ControllerState::kIdle; }, 3000));
  rig.step(200);  // motors off: nothing may drift
  const StepDelta d = delta_of(code);
  EXPECT_NEAR(rig.machine.plant().encoder_count(sim::Axis::kX) - x0, d.dx * kCps, kTol);
  EXPECT_NEAR(rig.machine.plant().encoder_count(sim::Axis::kY) - y0, d.dy * kCps, kTol);
  EXPECT_EQ(rig.controller().done_position().x, d.dx);
  EXPECT_EQ(rig.controller().done_position().y, d.dy);
}

INSTANTIATE_TEST_SUITE_P(AllCodes, EachCode, ::testing::Range(0, 9));

TEST(Motion, DiagonalMovesBothAxesTogether) {
  Rig rig;
  rig.start(0, 8);
  rig.codes(0, repeat(D::kNorthEast, 8));
  int32_t worst = 0;
  ASSERT_TRUE(rig.run_until(
      [&] {
        worst = std::max(worst, std::abs(rig.controller().measured_x() - rig.controller().measured_y()));
        return rig.state() == ControllerState::kIdle;
      },
      5000));
  EXPECT_LT(worst, 60) << "off the 45-degree line by " << worst << " counts";
}

TEST(Motion, ClosedPathOf1016CodesEndsAtItsStart) {
  core::ControllerConfig config;
  config.travel_y_mm = 500;  // the contour spans 437.5 x 450 mm
  Rig rig(config);
  rig.job_start = {160, 362};  // it runs x -158..191 and y -360..0 steps from its start
  const auto codes = sim::closed_contour(1016);
  rig.start(0, 1016);
  uint32_t sent = 0;  // next_index as the controller acknowledged it
  int32_t worst_x = 0, worst_y = 0;
  const bool finished = rig.run_until(
      [&] {
        if (sent < 1016 && rig.controller().queue().free_space() >= kMaxCodesPerFrame / 2) {
          const uint32_t n = std::min<uint32_t>(kMaxCodesPerFrame, 1016 - sent);
          sent = rig.ack(rig.codes(sent, {codes.begin() + sent, codes.begin() + sent + n})).next_index;
        }
        worst_x = std::max(worst_x, std::abs(rig.controller().following_error_x_q8() / 256));
        worst_y = std::max(worst_y, std::abs(rig.controller().following_error_y_q8() / 256));
        return rig.state() == ControllerState::kIdle;
      },
      200000);
  ASSERT_TRUE(finished) << "state " << int(rig.state()) << " fault " << int(rig.controller().fault())
                        << " done " << rig.controller().queue().done_index() << " sent " << sent;
  EXPECT_EQ(rig.controller().queue().done_index(), 1016u);
  EXPECT_EQ(rig.controller().done_position().x, 0);
  EXPECT_EQ(rig.controller().done_position().y, 0);
  EXPECT_NEAR(rig.controller().measured_x(), 0, kTol);
  EXPECT_NEAR(rig.controller().measured_y(), 0, kTol);
  EXPECT_EQ(rig.controller().underruns(), 0u);
  EXPECT_LT(worst_x, 240);
  EXPECT_LT(worst_y, 240);
}

}  // namespace
}  // namespace autoseal::test

// boot() clears the state a reset clears with one memset: its every field's default is zero.
TEST(ResetState, EveryDefaultIsZero) {
  static const autoseal::core::ResetState state;  // static: its padding zero-initialized too
  static const unsigned char zeros[sizeof(autoseal::core::ResetState)] = {};
  EXPECT_EQ(std::memcmp(&state, zeros, sizeof zeros), 0);
}
