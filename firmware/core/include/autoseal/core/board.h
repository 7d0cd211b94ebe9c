// The seam between the portable core and a board: what one control tick reads and writes, and the
// main-loop glue that moves them between a Board and the Controller with static dispatch.
//
// A Board is any type with these members (a template parameter, so no virtual calls):
//   bool take_tick();                  // true once per control period (a timer ISR sets a flag)
//   int32_t encoder_x(); encoder_y();  // x4 quadrature counts, read consistently
//   bool estop_asserted();
//   uint8_t limit_switches();          // pressed bits (LimitSwitchId): an NC input reading high
//   uint8_t take_limit_trips();        // switches whose press cut the motors in the interrupt
//                                      // since the last call (see arm_limits), then cleared
//   uint8_t buttons();                 // operator buttons pressed now, raw: kButton* bits
//   uint16_t uart_overruns();          // RX bytes lost since boot (hardware overrun or full ring)
//   uint16_t uart_frame_errors();      // RX bytes with a frame error since boot
//   void set_drive(int16_t x, int16_t y);  // signed PWM, sign = direction, 0 = motor off
//   void set_valve(bool open);
//   void set_nozzle(bool down);        // the nozzle-lift output
//   void arm_limits(uint8_t switches); // a press of one of these while its axis drives toward
//                                      // it cuts both motors at once (the pin's interrupt) and
//                                      // is reported by take_limit_trips()
//   bool eeprom_ready();               // no EEPROM write under way
//   uint8_t eeprom_read(uint16_t address);
//   void eeprom_write(uint16_t address, uint8_t value);  // starts one byte's write, returns
//   void kick_tx();                    // there are bytes in the TX ring: start sending
//   SerialRx& rx(); SerialTx& tx();    // the rings the UART ISRs fill and drain
// Encoders, switches and the e-stop may be interrupt driven; everything here runs in the main
// loop.
#ifndef AUTOSEAL_CORE_BOARD_H
#define AUTOSEAL_CORE_BOARD_H

#include <stdint.h>

#include "autoseal/core/spsc_ring.h"

namespace autoseal {
namespace core {

using SerialRx = SpscRing<256>;
using SerialTx = SpscRing<256>;

// The operator buttons' raw bits in SensorSample::buttons (the controller debounces them).
constexpr uint8_t kButtonCycleStart = 1u << 0;  // cycle start / resume
constexpr uint8_t kButtonFeedHold = 1u << 1;
constexpr uint8_t kButtonAbort = 1u << 2;

struct SensorSample {
  int32_t encoder_x;
  int32_t encoder_y;
  bool estop;
  uint16_t uart_overruns;  // the board's counts since boot, reported in STATUS
  uint16_t uart_frame_errors;
  uint8_t switches;      // limit switches pressed (limit_switch_bit)
  uint8_t limit_trips;   // switches that cut the motors in the interrupt since the last tick
  uint8_t buttons;       // kButton* bits, raw
};

struct ActuatorCommand {
  int16_t drive_x;  // -kPwmMax..kPwmMax
  int16_t drive_y;
  bool valve;
  bool nozzle_down;
  uint8_t armed_limits;  // limit_switch_bit()s whose press cuts the motors (Board::arm_limits)
};

// Motors and valve off, nozzle up, every limit armed.
constexpr ActuatorCommand kMotorsOff = {0, 0, false, false, 0x0F};

// The control period, when one is due: sensors in, controller, actuators out. True if it ran.
template <typename Board, typename Controller>
__attribute__((noinline)) bool run_control_tick(Board& board, Controller& controller) {
  if (!board.take_tick()) {
    return false;
  }
  const SensorSample in = {board.encoder_x(),      board.encoder_y(),
                           board.estop_asserted(),  board.uart_overruns(),
                           board.uart_frame_errors(), board.limit_switches(),
                           board.take_limit_trips(), board.buttons()};
  const ActuatorCommand out = controller.control_tick(in);
  board.arm_limits(out.armed_limits);
  board.set_drive(out.drive_x, out.drive_y);
  board.set_valve(out.valve);
  board.set_nozzle(out.nozzle_down);
  return true;
}

// Boot: the settings from the EEPROM (the image at Controller::kSettingsEepromAddress), defaults when it is blank or
// corrupt. Before Controller::boot().
template <typename Board, typename Controller>
void load_settings(Board& board, Controller& controller) {
  uint8_t image[Controller::kSettingsImageSize];
  for (uint16_t i = 0; i < Controller::kSettingsImageSize; ++i) {
    image[i] = board.eeprom_read(static_cast<uint16_t>(Controller::kSettingsEepromAddress + i));
  }
  controller.load_settings(image);
}

// A settings save in progress: one byte a pass, only when the EEPROM is free (a byte takes
// about 3.4 ms on the AVR; the loop never waits for it), bytes already equal skipped.
template <typename Board, typename Controller>
void run_settings_save(Board& board, Controller& controller) {
  uint16_t address = 0;
  uint8_t value = 0;
  if (!controller.settings_byte_due(&address, &value) || !board.eeprom_ready()) {
    return;
  }
  if (board.eeprom_read(address) != value) {
    board.eeprom_write(address, value);
  }
  controller.settings_byte_written();
}

// The protocol's share of a pass: one frame handled or sent at most, then start transmitting.
template <typename Board, typename Controller>
void run_protocol(Board& board, Controller& controller) {
  controller.service();
  run_settings_save(board, controller);
  if (!board.tx().empty()) {
    board.kick_tx();
  }
}

// One pass of the main loop: a control tick when one is due, then the protocol.
template <typename Board, typename Controller>
void run_once(Board& board, Controller& controller) {
  run_control_tick(board, controller);
  run_protocol(board, controller);
}

}  // namespace core
}  // namespace autoseal

#endif  // AUTOSEAL_CORE_BOARD_H
