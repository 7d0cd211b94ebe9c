// sim/machine.h's ControllerView as sealsim reads it: from the wire (WireMonitor: HELLO's geometry
// and travel, every field of STATUS) and from the host core (its status() and hello()), so the
// image and the host core give sealsim the same machine fields.
#include <gtest/gtest.h>

#include <vector>

#include "autoseal/messages.h"
#include "autoseal/sim/machine.h"

namespace {

using namespace autoseal;

std::vector<uint8_t> wire(const auto& message, uint8_t seq) {
  std::vector<uint8_t> out(kMaxWireFrameSize);
  out.resize(encode_message(message, seq, out.data(), out.size()));
  return out;
}

TEST(WireMonitor, CarriesHellosGeometryAndEveryMachineFieldOfStatus) {
  sim::WireMonitor monitor;
  HelloMsg hello{};
  hello.protocol_version = kProtocolVersion;
  hello.session_id = 0x1234;
  hello.queue_capacity = 512;
  hello.counts_per_step = 480;
  hello.step_um = 1250;
  hello.max_codes_per_frame = kMaxCodesPerFrame;
  hello.reset_cause = ResetCause::kPowerOn;
  hello.travel_x_mm = 480;
  hello.travel_y_mm = 390;
  hello.homing_seek_mm_s = 15;
  hello.homing_feed_mm_s = 2;
  hello.homing_pulloff_um = 2000;
  hello.settings_count = 10;
  hello.settings_origin = SettingsOrigin::kStored;
  const auto h = wire(hello, 1);
  ASSERT_FALSE(h.empty());
  monitor.feed(h.data(), h.size());
  EXPECT_EQ(monitor.view().session_id, 0x1234u);
  EXPECT_EQ(monitor.view().travel_x_mm, 480);
  EXPECT_EQ(monitor.view().travel_y_mm, 390);
  EXPECT_EQ(monitor.view().counts_per_step, 480);

  StatusMsg s{};
  s.session_id = 0x1234;
  s.state = ControllerState::kFault;
  s.fault = FaultCode::kLimit;
  s.fault_detail = static_cast<uint8_t>(LimitSwitchId::kYMax);
  s.machine_x_counts = 96000;  // 250 mm
  s.machine_y_counts = -384;   // -1 mm
  s.inputs = limit_switch_bit(LimitSwitchId::kYMax) | kInputFeedHold | kInputEstop;
  s.flags = kFlagHomed | kFlagValveOpen | kFlagNozzleDown;
  s.settings_origin = SettingsOrigin::kStored;
  s.job_end = JobEnd::kFault;
  const auto st = wire(s, 2);
  ASSERT_FALSE(st.empty());
  monitor.feed(st.data(), st.size());
  const sim::ControllerView& v = monitor.view();
  EXPECT_EQ(v.state, ControllerState::kFault);
  EXPECT_EQ(v.fault, FaultCode::kLimit);
  EXPECT_EQ(v.fault_detail, static_cast<uint8_t>(LimitSwitchId::kYMax));
  EXPECT_TRUE(v.homed);
  EXPECT_TRUE(v.valve_open);
  EXPECT_TRUE(v.nozzle_down);
  EXPECT_TRUE(v.estop);
  EXPECT_EQ(v.switches, limit_switch_bit(LimitSwitchId::kYMax));
  EXPECT_EQ(v.buttons, kInputFeedHold);
  EXPECT_EQ(v.job_end, JobEnd::kFault);
  EXPECT_DOUBLE_EQ(sim::machine_mm(v, v.machine_x_counts), 250.0);
  EXPECT_DOUBLE_EQ(sim::machine_mm(v, v.machine_y_counts), -1.0);

  // A reset forgets the session's state, not the machine's geometry.
  monitor.reset();
  EXPECT_FALSE(monitor.view().homed);
  EXPECT_EQ(monitor.view().counts_per_step, 480);
  EXPECT_EQ(monitor.view().travel_x_mm, 480);
}

TEST(HostMachineView, GivesTheControllersGeometryTravelAndMachinePosition) {
  sim::PlantParams plant;
  plant.limits = true;
  plant.x.start_mm = 100;
  plant.y.start_mm = 50;
  core::ControllerConfig config;
  auto machine = sim::make_host_machine(plant, config, 0, 3);
  machine->step();
  const sim::ControllerView v = machine->view();
  EXPECT_EQ(v.counts_per_step, 480);
  EXPECT_EQ(v.step_um, 1250);
  EXPECT_EQ(v.travel_x_mm, config.travel_x_mm);
  EXPECT_EQ(v.travel_y_mm, config.travel_y_mm);
  EXPECT_FALSE(v.homed) << "not homed at boot";
  // Before homing, machine counts are from the power-up position: the carriage has not moved.
  EXPECT_EQ(v.machine_x_counts, 0);
  EXPECT_EQ(v.machine_y_counts, 0);
  EXPECT_EQ(v.switches, 0) << "mid-table, no switch pressed";
  EXPECT_FALSE(machine->valve_open());
  EXPECT_FALSE(machine->nozzle_down());
}

}  // namespace
