// sealfw: the autoseal controller on an Arduino Mega 2560. Motors off at boot, then the portable
// core (firmware/core) runs behind the ATmega2560 board, one main loop, interrupts only for bytes,
// encoder edges and the control tick.
#include <avr/interrupt.h>

#include "autoseal/core/board.h"
#include "autoseal/core/controller.h"
#include "board.h"

namespace {

autoseal::mega2560::Board g_board;
autoseal::core::Controller g_controller(g_board.rx(), g_board.tx(),
                                        autoseal::core::ControllerConfig());

}  // namespace

int main() {
  g_board.init();
  g_controller.boot(g_board.make_session_id(), g_board.reset_cause());
  sei();
  for (;;) {
    g_board.service_watchdog();
    autoseal::core::run_once(g_board, g_controller);
    g_board.show_state(g_controller.state(), g_controller.ticks());
  }
}
