// AVR link check for the portable core: the whole controller behind a board of volatile stand-in
// registers, so the firmware build reports the core's real flash and static RAM. Not a firmware
// image (boards/mega2560 is); nothing here touches <avr/...>.
#include <stdint.h>

#include "autoseal/core/board.h"
#include "autoseal/core/controller.h"

namespace {

volatile uint8_t g_tick_flag;
volatile int32_t g_encoder_x;
volatile int32_t g_encoder_y;
volatile uint8_t g_estop;
volatile uint16_t g_uart_overruns;
volatile uint16_t g_uart_frame_errors;
volatile int16_t g_drive_x;
volatile int16_t g_drive_y;
volatile uint8_t g_valve;
volatile uint8_t g_tx_kicks;
volatile uint8_t g_switches;
volatile uint8_t g_limit_trips;
volatile uint8_t g_buttons;
volatile uint8_t g_nozzle;
volatile uint8_t g_armed;
volatile uint8_t g_eeprom_ready;
volatile uint8_t g_eeprom[256];

autoseal::core::SerialRx g_rx;
autoseal::core::SerialTx g_tx;

struct StandInBoard {
  bool take_tick() {
    if (g_tick_flag == 0) return false;
    g_tick_flag = 0;
    return true;
  }
  int32_t encoder_x() { return g_encoder_x; }
  int32_t encoder_y() { return g_encoder_y; }
  bool estop_asserted() { return g_estop != 0; }
  uint16_t uart_overruns() { return g_uart_overruns; }
  uint16_t uart_frame_errors() { return g_uart_frame_errors; }
  void set_drive(int16_t x, int16_t y) {
    g_drive_x = x;
    g_drive_y = y;
  }
  void set_valve(bool open) { g_valve = open ? 1 : 0; }
  uint8_t limit_switches() { return g_switches; }
  uint8_t take_limit_trips() { return g_limit_trips; }
  uint8_t buttons() { return g_buttons; }
  void set_nozzle(bool down) { g_nozzle = down ? 1 : 0; }
  void arm_limits(uint8_t switches) { g_armed = switches; }
  bool eeprom_ready() { return g_eeprom_ready != 0; }
  uint8_t eeprom_read(uint16_t address) { return g_eeprom[address % sizeof g_eeprom]; }
  void eeprom_write(uint16_t address, uint8_t value) { g_eeprom[address % sizeof g_eeprom] = value; }
  void kick_tx() { g_tx_kicks = static_cast<uint8_t>(g_tx_kicks + 1); }
  autoseal::core::SerialRx& rx() { return g_rx; }
  autoseal::core::SerialTx& tx() { return g_tx; }
};

}  // namespace

int main() {
  static autoseal::core::ControllerStorage storage;
  static autoseal::core::Controller controller(g_rx, g_tx, storage,
                                               autoseal::core::ControllerConfig());
  StandInBoard board;
  autoseal::core::load_settings(board, controller);
  controller.boot(0x12345678u, autoseal::ResetCause::kPowerOn);
  for (;;) {
    autoseal::core::run_once(board, controller);
  }
}
