// The ATmega2560 board behind the core's board seam (firmware/core/.../board.h): UART0 with
// interrupt-fed rings, Timer4 PWM to the H-bridge, x4 encoder decoding on INT2..INT5, the 1 kHz
// control tick on Timer1, the valve and the nozzle lift, the e-stop, the four limit switches
// (pin-change interrupts that cut the motors, as the e-stop's does), the operator buttons, the
// status LED, the EEPROM and the AVR watchdog.
#ifndef AUTOSEAL_BOARDS_MEGA2560_BOARD_H
#define AUTOSEAL_BOARDS_MEGA2560_BOARD_H

#include <stdint.h>

#include "autoseal/core/board.h"
#include "autoseal/messages.h"

namespace autoseal {
namespace mega2560 {

// The UART rings, filled and drained by the UART interrupts (board.cpp); at namespace scope so
// the controller that reads and writes them can be set up at compile time.
extern core::SerialRx g_serial_rx;
extern core::SerialTx g_serial_tx;

class Board {
 public:
  // Motors off first, then every peripheral; interrupts stay off until the caller enables them.
  void init();

  // What the reset was (from MCUSR, saved before anything cleared it).
  ResetCause reset_cause() const;
  // A per-boot session id: an EEPROM boot counter mixed with SRAM and ADC noise, never 0, and
  // different after every reset even in a simulator whose RAM powers up as zeros.
  uint32_t make_session_id();

  // The core's board interface (main loop only).
  bool take_tick();
  int32_t encoder_x();
  int32_t encoder_y();
  bool estop_asserted();
  uint16_t uart_overruns();      // RX bytes lost since boot: UART overrun or a full RX ring
  uint16_t uart_frame_errors();  // RX bytes with a frame error since boot
  void set_drive(int16_t x, int16_t y);
  void set_valve(bool open);
  uint8_t limit_switches();
  uint8_t take_limit_trips();
  uint8_t buttons();
  void set_nozzle(bool down);
  void arm_limits(uint8_t switches);
  bool eeprom_ready();
  uint8_t eeprom_read(uint16_t address);
  void eeprom_write(uint16_t address, uint8_t value);
  void kick_tx();
  core::SerialRx& rx();
  core::SerialTx& tx();

  // Main loop housekeeping: feeds the watchdog and blinks the LED by state.
  void service_watchdog();
  void show_state(ControllerState state, uint32_t ticks);
  // Control ticks the main loop came too late for (each one is a missed control period).
  uint16_t missed_ticks() const;
};

}  // namespace mega2560
}  // namespace autoseal

#endif  // AUTOSEAL_BOARDS_MEGA2560_BOARD_H
