#include "autoseal/sim/sim_machine.h"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace autoseal::sim {

namespace {
constexpr int kProtocolPassesPerPeriod = 16;
constexpr int kLimitSlicesPerPeriod = 10;  // 100 us each: two plant substeps
}

// The Board of core/board.h for the simulated machine.
struct SimMachine::Board {
  SimMachine& m;
  bool take_tick() { return true; }  // step() is one control period
  int32_t encoder_x() { return m.plant_.encoder_count(Axis::kX); }
  int32_t encoder_y() { return m.plant_.encoder_count(Axis::kY); }
  bool estop_asserted() { return m.estop_; }
  // A full RX ring is the simulated UART's overrun; its wire has no bit timing to get wrong.
  uint16_t uart_overruns() {
    return static_cast<uint16_t>(std::min<uint32_t>(m.rx_overruns_ - m.rx_overruns_at_boot_, 0xFFFF));
  }
  uint16_t uart_frame_errors() { return 0; }
  uint8_t limit_switches() {
    uint8_t pressed = 0;
    for (int i = 0; i < kLimitSwitchCount; ++i) {
      if (m.plant_.limit_input(static_cast<LimitSwitch>(i))) pressed |= static_cast<uint8_t>(1u << i);
    }
    return pressed;
  }
  uint8_t take_limit_trips() {
    const uint8_t trips = m.limit_trips_;
    m.limit_trips_ = 0;
    return trips;
  }
  uint8_t buttons() { return m.buttons_; }
  void set_nozzle(bool down) { m.last_command_.nozzle_down = down; }
  void arm_limits(uint8_t switches) { m.armed_limits_ = switches; m.last_command_.armed_limits = switches; }
  bool eeprom_ready() { return true; }
  uint8_t eeprom_read(uint16_t address) { return m.eeprom_.at(address); }
  void eeprom_write(uint16_t address, uint8_t value) { m.eeprom_.at(address) = value; }
  void set_drive(int16_t x, int16_t y) {
    m.last_command_.drive_x = x;
    m.last_command_.drive_y = y;
    m.plant_.set_drive(Axis::kX, x);
    m.plant_.set_drive(Axis::kY, y);
    m.check_limit_interrupt();  // a drive toward a pressed armed switch is cut at once
  }
  void set_valve(bool open) { m.last_command_.valve = open; }
  void kick_tx() {}
  core::SerialRx& rx() { return m.rx_; }
  core::SerialTx& tx() { return m.tx_; }
};

SimMachine::SimMachine(const PlantParams& plant, const core::ControllerConfig& config,
                       uint32_t baud, uint64_t seed)
    : defaults_(config), controller_(rx_, tx_, controller_storage_, config), plant_(plant), random_(seed), baud_(baud) {
  controller_.set_code_done_observer(&SimMachine::on_code_done, this);
  reset(ResetCause::kSimulated);
}

void SimMachine::on_code_done(void* self, const core::CodeDone& done) {
  auto* machine = static_cast<SimMachine*>(self);
  if (machine->code_done_) machine->code_done_(done);
}

void SimMachine::reset(ResetCause cause) {
  plant_.set_drive(Axis::kX, 0);
  plant_.set_drive(Axis::kY, 0);
  last_command_ = core::kMotorsOff;
  armed_limits_ = core::kMotorsOff.armed_limits;
  limit_trips_ = 0;
  rx_.clear();
  rx_overruns_at_boot_ = rx_overruns_;
  uint8_t byte = 0;
  while (tx_.pop(&byte)) {
  }
  uint32_t id = 0;
  while (id == 0) id = static_cast<uint32_t>(random_());
  Board board{*this};
  controller_.restore_defaults(defaults_);  // what a SET changed was in RAM: gone
  core::load_settings(board, controller_);
  controller_.boot(id, cause);
}

void SimMachine::set_eeprom(const std::vector<uint8_t>& bytes) {
  if (bytes.size() != kEepromSize) {
    throw std::invalid_argument("an EEPROM image of " + std::to_string(bytes.size()) +
                                " bytes; the ATmega2560's has " + std::to_string(kEepromSize));
  }
  eeprom_ = bytes;
}

void SimMachine::host_write(const uint8_t* data, size_t size) {
  to_controller_.insert(to_controller_.end(), data, data + size);
}

std::vector<uint8_t> SimMachine::host_read() {
  std::vector<uint8_t> out(to_host_.begin(), to_host_.end());
  to_host_.clear();
  return out;
}

void SimMachine::move_wire_bytes() {
  const double per_ms = baud_ == 0 ? 1e9 : baud_ / 10.0 / 1000.0;
  rx_budget_ = std::min(rx_budget_ + per_ms, per_ms + 1.0);
  while (rx_budget_ >= 1.0 && !to_controller_.empty()) {
    if (!rx_.push(to_controller_.front())) ++rx_overruns_;  // a real UART overruns too
    to_controller_.pop_front();
    rx_budget_ -= 1.0;
  }
  tx_budget_ = std::min(tx_budget_ + per_ms, per_ms + 1.0);
  uint8_t byte = 0;
  while (tx_budget_ >= 1.0 && tx_.pop(&byte)) {
    to_host_.push_back(byte);
    tx_budget_ -= 1.0;
  }
}

void SimMachine::step() {
  Board board{*this};
  move_wire_bytes();
  core::run_control_tick(board, controller_);
  // The ATmega2560 goes round its main loop tens of times in a control period, and each pass
  // handles or sends at most one frame; so does this one, a bounded number of times.
  for (int pass = 0; pass < kProtocolPassesPerPeriod; ++pass) {
    core::run_protocol(board, controller_);
  }
  // The period in slices, the board's limit interrupt between them: the pin-change ISR cuts
  // the drives within microseconds of a press, long before the next control tick.
  for (int slice = 0; slice < kLimitSlicesPerPeriod; ++slice) {
    plant_.advance(core::kControlPeriodUs * 1e-6 / kLimitSlicesPerPeriod);
    check_limit_interrupt();
  }
  ++elapsed_ms_;
}

void SimMachine::check_limit_interrupt() {
  // The board's ISR: an armed switch that reads pressed while its axis drives toward it cuts
  // both drives and is reported once (take_limit_trips).
  const int drive[2] = {last_command_.drive_x, last_command_.drive_y};
  uint8_t trips = 0;
  for (int i = 0; i < kLimitSwitchCount; ++i) {
    const auto s = static_cast<LimitSwitch>(i);
    const int d = drive[static_cast<int>(axis_of(s))];
    const bool toward = is_min_switch(s) ? d < 0 : d > 0;
    if ((armed_limits_ & (1u << i)) != 0 && toward && plant_.limit_input(s)) {
      trips = static_cast<uint8_t>(trips | (1u << i));
    }
  }
  if (trips == 0) return;
  limit_trips_ = static_cast<uint8_t>(limit_trips_ | trips);
  limit_trips_seen_ = static_cast<uint8_t>(limit_trips_seen_ | trips);
  last_command_.drive_x = 0;
  last_command_.drive_y = 0;
  plant_.set_drive(Axis::kX, 0);
  plant_.set_drive(Axis::kY, 0);
}

void SimMachine::run_ms(uint32_t ms) {
  for (uint32_t i = 0; i < ms; ++i) step();
}

}  // namespace autoseal::sim
