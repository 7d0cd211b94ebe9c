// The seam between the portable core and a board: what one control tick reads and writes, and the
// main-loop glue that moves them between a Board and the Controller with static dispatch.
//
// A Board is any type with these members (a template parameter, so no virtual calls):
//   bool take_tick();                  // true once per control period (a timer ISR sets a flag)
//   int32_t encoder_x(); encoder_y();  // x4 quadrature counts, read consistently
//   bool estop_asserted();
//   uint16_t uart_overruns();          // RX bytes lost since boot (hardware overrun or full ring)
//   uint16_t uart_frame_errors();      // RX bytes with a frame error since boot
//   void set_drive(int16_t x, int16_t y);  // signed PWM, sign = direction, 0 = motor off
//   void set_valve(bool open);
//   void kick_tx();                    // there are bytes in the TX ring: start sending
//   SerialRx& rx(); SerialTx& tx();    // the rings the UART ISRs fill and drain
// Encoders and the e-stop may be interrupt driven; everything here runs in the main loop.
#ifndef AUTOSEAL_CORE_BOARD_H
#define AUTOSEAL_CORE_BOARD_H

#include <stdint.h>

#include "autoseal/core/spsc_ring.h"

namespace autoseal {
namespace core {

using SerialRx = SpscRing<256>;
using SerialTx = SpscRing<256>;

struct SensorSample {
  int32_t encoder_x;
  int32_t encoder_y;
  bool estop;
  uint16_t uart_overruns;  // the board's counts since boot, reported in STATUS
  uint16_t uart_frame_errors;
};

struct ActuatorCommand {
  int16_t drive_x;  // -kPwmMax..kPwmMax
  int16_t drive_y;
  bool valve;
};

constexpr ActuatorCommand kMotorsOff = {0, 0, false};

// The control period, when one is due: sensors in, controller, actuators out. True if it ran.
template <typename Board, typename Controller>
bool run_control_tick(Board& board, Controller& controller) {
  if (!board.take_tick()) {
    return false;
  }
  const SensorSample in = {board.encoder_x(), board.encoder_y(), board.estop_asserted(),
                           board.uart_overruns(), board.uart_frame_errors()};
  const ActuatorCommand out = controller.control_tick(in);
  board.set_drive(out.drive_x, out.drive_y);
  board.set_valve(out.valve);
  return true;
}

// The protocol's share of a pass: one frame handled or sent at most, then start transmitting.
template <typename Board, typename Controller>
void run_protocol(Board& board, Controller& controller) {
  controller.service();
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
