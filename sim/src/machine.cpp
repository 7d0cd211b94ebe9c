#include "autoseal/sim/machine.h"

#include <algorithm>
#include <cmath>

#include "autoseal/sim/sim_machine.h"

namespace autoseal::sim {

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
    } else if (decode_message(decoder_, &ack) == DecodeResult::kOk) {
      view_.session_id = ack.session_id;
      view_.state = ack.state;
      view_.done_index = ack.done_index;
    } else if (decode_message(decoder_, &status) == DecodeResult::kOk) {
      view_.session_id = status.session_id;
      view_.state = status.state;
      view_.fault = status.fault;
      view_.hold_reason = status.hold_reason;
      view_.internal_fault = status.internal_fault;
      view_.done_index = status.done_index;
      view_.end_index = status.end_index;
      view_.underruns = status.underruns;
      view_.link = status.link;
    }
  }
}

void WireMonitor::reset() {
  decoder_.reset();
  view_ = ControllerView{};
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
    v.state = c.state();
    v.fault = c.fault();
    v.hold_reason = c.hold_reason();
    v.internal_fault = c.internal_fault();
    v.session_id = c.session_id();
    v.done_index = c.queue().done_index();
    v.end_index = c.end_index();
    v.underruns = c.underruns();
    v.link = c.link();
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
