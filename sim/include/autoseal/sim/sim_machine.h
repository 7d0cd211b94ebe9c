// The firmware core on a host-simulated board: the plant stands in for motors, encoders, limit
// switches and buttons, two byte queues stand in for the UART wire (paced at the emulated baud
// rate), and time is simulated in whole control periods. Like the Mega's pin-change interrupt,
// the board cuts both drives when an armed limit switch reads pressed while its axis drives toward
// it (checked every 100 us of the plant) and reports it once to the core (take_limit_trips). Used by sealsim, the controller tests and the benchmark.
#pragma once

#include <cstdint>
#include <deque>
#include <functional>
#include <random>
#include <vector>

#include "autoseal/core/board.h"
#include "autoseal/core/controller.h"
#include "autoseal/sim/plant.h"

namespace autoseal::sim {

class SimMachine {
 public:
  // baud 0 moves bytes without delay (unit tests); otherwise 10 bit times per byte (8N1).
  SimMachine(const PlantParams& plant, const core::ControllerConfig& config, uint32_t baud,
             uint64_t seed);

  // Power-on or injected reset: fresh nonzero session id, motors off, rings and queue lost, HELLO.
  void reset(ResetCause cause);

  // One control period (1 ms of simulated time).
  void step();
  void run_ms(uint32_t ms);

  // Host end of the wire.
  void host_write(const uint8_t* data, size_t size);
  void host_write(const std::vector<uint8_t>& bytes) { host_write(bytes.data(), bytes.size()); }
  std::vector<uint8_t> host_read();

  void set_estop(bool asserted) { estop_ = asserted; }
  // The operator buttons as their pins read now (core::kButton* bits; the core debounces).
  void set_buttons(uint8_t raw) { buttons_ = raw; }
  // Switches whose press the emulated limit interrupt answered by cutting the drives, since
  // construction (for tests; the core's own reports come through take_limit_trips).
  uint8_t limit_trips_seen() const { return limit_trips_seen_; }

  // The board's EEPROM (the ATmega2560's 4 KiB, kEepromSize bytes; blank is 0xFF): the settings
  // image the controller loads at boot and writes on SAVE_SETTINGS. It outlives reset(); new
  // bytes take effect at the next one. set_eeprom throws std::invalid_argument for another size.
  static constexpr size_t kEepromSize = 4096;
  const std::vector<uint8_t>& eeprom() const { return eeprom_; }
  void set_eeprom(const std::vector<uint8_t>& bytes);
  void set_code_done(std::function<void(const core::CodeDone&)> fn) { code_done_ = std::move(fn); }

  core::Controller& controller() { return controller_; }
  const core::Controller& controller() const { return controller_; }
  Plant& plant() { return plant_; }
  const Plant& plant() const { return plant_; }
  uint64_t elapsed_ms() const { return elapsed_ms_; }
  double time_s() const { return static_cast<double>(elapsed_ms_) / 1000.0; }
  uint32_t rx_overruns() const { return rx_overruns_; }
  core::ActuatorCommand last_command() const { return last_command_; }

 private:
  struct Board;
  static void on_code_done(void* self, const core::CodeDone& done);
  void move_wire_bytes();
  void check_limit_interrupt();

  core::SerialRx rx_;
  core::SerialTx tx_;
  core::ControllerConfig defaults_;  // the image's: what a reset brings back before the EEPROM's
  core::ControllerStorage controller_storage_{};
  core::Controller controller_;
  Plant plant_;
  std::mt19937_64 random_;
  uint32_t baud_;
  double rx_budget_ = 0;
  double tx_budget_ = 0;
  std::deque<uint8_t> to_controller_;
  std::deque<uint8_t> to_host_;
  std::function<void(const core::CodeDone&)> code_done_;
  core::ActuatorCommand last_command_ = core::kMotorsOff;
  bool estop_ = false;
  uint8_t buttons_ = 0;
  uint8_t armed_limits_ = core::kMotorsOff.armed_limits;
  uint8_t limit_trips_ = 0;       // not yet taken by the core
  uint8_t limit_trips_seen_ = 0;
  std::vector<uint8_t> eeprom_ = std::vector<uint8_t>(kEepromSize, 0xFF);
  uint64_t elapsed_ms_ = 0;
  uint32_t rx_overruns_ = 0;     // since construction
  uint32_t rx_overruns_at_boot_ = 0;  // the count at the last reset: STATUS reports since boot
};

}  // namespace autoseal::sim
