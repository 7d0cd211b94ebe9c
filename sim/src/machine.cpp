#include "autoseal/sim/machine.h"

#include <algorithm>
#include <cmath>

#include "autoseal/sim/sim_machine.h"

#include <stdexcept>

namespace autoseal::sim {

void apply_status(const StatusMsg& status, ControllerView& v) {
  v.session_id = status.session_id;
  v.state = status.state;
  v.fault = status.fault;
  v.hold_reason = status.hold_reason;
  v.internal_fault = status.internal_fault;
  v.done_index = status.done_index;
  v.end_index = status.end_index;
  v.underruns = status.underruns;
  v.link = status.link;
  v.homed = (status.flags & kFlagHomed) != 0;
  v.machine_x_counts = status.machine_x_counts;
  v.machine_y_counts = status.machine_y_counts;
  v.switches = static_cast<uint8_t>(status.inputs & 0x0F);
  v.buttons = static_cast<uint8_t>(status.inputs & (kInputCycleStart | kInputFeedHold | kInputAbort));
  v.estop = (status.inputs & kInputEstop) != 0;
  v.valve_open = (status.flags & kFlagValveOpen) != 0;
  v.nozzle_down = (status.flags & kFlagNozzleDown) != 0;
  v.fault_detail = status.fault_detail;
  v.job_end = status.job_end;
  v.settings_origin = status.settings_origin;
  v.flags = status.flags;
}

double machine_mm(const ControllerView& v, int32_t counts) {
  if (v.counts_per_step == 0) return 0;
  return static_cast<double>(counts) * v.step_um / v.counts_per_step / 1000.0;
}

void Machine::set_switch_fault(LimitSwitch, SwitchFault) {
  throw std::runtime_error("--switch-fault with a time: not with this controller (" +
                           description() + "); give the fault from power-up instead");
}

void WireMonitor::feed(const uint8_t* data, size_t size) {
  for (size_t i = 0; i < size; ++i) {
    if (decoder_.push(data[i]) != FrameStatus::kFrame) continue;
    ++frames_;
    HelloMsg hello;
    AckMsg ack;
    StatusMsg status;
    if (decode_message(decoder_, &hello) == DecodeResult::kOk) {
      view_ = ControllerView{};
      view_.session_id = hello.session_id;
      view_.counts_per_step = hello.counts_per_step;
      view_.step_um = hello.step_um;
      view_.travel_x_mm = hello.travel_x_mm;
      view_.travel_y_mm = hello.travel_y_mm;
      view_.settings_origin = hello.settings_origin;
    } else if (decode_message(decoder_, &ack) == DecodeResult::kOk) {
      view_.session_id = ack.session_id;
      view_.state = ack.state;
      view_.done_index = ack.done_index;
    } else if (decode_message(decoder_, &status) == DecodeResult::kOk) {
      apply_status(status, view_);
    }
  }
}

void WireMonitor::reset() {
  decoder_.reset();
  // The geometry and travel stay until the next HELLO says otherwise.
  ControllerView fresh;
  fresh.counts_per_step = view_.counts_per_step;
  fresh.step_um = view_.step_um;
  fresh.travel_x_mm = view_.travel_x_mm;
  fresh.travel_y_mm = view_.travel_y_mm;
  view_ = fresh;
}

namespace {

class HostMachine final : public Machine {
 public:
  HostMachine(const PlantParams& plant, const core::ControllerConfig& config, uint32_t baud,
              uint64_t seed, double link_timeout_scale)
      : m_(plant, config, baud, seed) {
    const double q8 = std::clamp(std::round(link_timeout_scale * 256.0), 1.0, 65535.0);
    m_.controller().set_link_timeout_scale_q8(static_cast<uint16_t>(q8));
  }

  std::string description() const override { return "firmware core on the host"; }
  void step() override { m_.step(); }
  void reset(ResetCause cause) override { m_.reset(cause); }
  bool hang_main_loop() override { return false; }
  void host_write(const uint8_t* data, size_t size) override { m_.host_write(data, size); }
  std::vector<uint8_t> host_read() override { return m_.host_read(); }
  void set_estop(bool asserted) override { m_.set_estop(asserted); }
  void set_switch_fault(LimitSwitch which, SwitchFault fault) override {
    m_.plant().set_switch_fault(which, fault);
  }
  bool valve_open() const override { return m_.last_command().valve; }
  bool nozzle_down() const override { return m_.last_command().nozzle_down; }
  std::vector<uint8_t> eeprom() const override { return m_.eeprom(); }
  void load_eeprom(const std::vector<uint8_t>& bytes) override {
    m_.set_eeprom(bytes);
    m_.reset(ResetCause::kSimulated);  // sealsim's start, again: nothing has run yet
  }
  void set_code_done(std::function<void(const core::CodeDone&)> fn) override {
    m_.set_code_done(std::move(fn));
  }
  ControllerView view() const override {
    const core::Controller& c = m_.controller();
    ControllerView v;
    apply_status(c.status(), v);
    // The few a STATUS narrows: the counters in full.
    v.done_index = c.queue().done_index();
    v.end_index = c.end_index();
    v.underruns = c.underruns();
    const HelloMsg hello = c.hello();
    v.counts_per_step = hello.counts_per_step;
    v.step_um = hello.step_um;
    v.travel_x_mm = hello.travel_x_mm;
    v.travel_y_mm = hello.travel_y_mm;
    v.following_error_x_counts = c.following_error_x_q8() / 256.0;
    v.following_error_y_counts = c.following_error_y_q8() / 256.0;
    return v;
  }
  const Plant& plant() const override { return m_.plant(); }
  int drive_x() const override { return m_.last_command().drive_x; }
  int drive_y() const override { return m_.last_command().drive_y; }
  uint64_t elapsed_ms() const override { return m_.elapsed_ms(); }

 private:
  SimMachine m_;
};

}  // namespace

std::unique_ptr<Machine> make_host_machine(const PlantParams& plant,
                                           const core::ControllerConfig& config, uint32_t baud,
                                           uint64_t seed, double link_timeout_scale) {
  return std::make_unique<HostMachine>(plant, config, baud, seed, link_timeout_scale);
}

}  // namespace autoseal::sim
