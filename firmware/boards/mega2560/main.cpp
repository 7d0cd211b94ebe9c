// sealfw: the autoseal controller on an Arduino Mega 2560. Motors off at boot, then the portable
// core (firmware/core) runs behind the ATmega2560 board, one main loop, interrupts only for bytes,
// encoder edges and the control tick.
#include <avr/interrupt.h>
#include <avr/io.h>
#include <string.h>

#include "autoseal/core/board.h"
#include "autoseal/core/controller.h"
#include "board.h"
#include "probe.h"

using autoseal::mega2560::kProbeSize;

extern "C" {
// Read by the simavr harness by its symbol name (probe.h); `used` keeps LTO from dropping it.
volatile uint8_t sealfw_probe[kProbeSize] __attribute__((used));
}

namespace {

namespace mega2560 = autoseal::mega2560;

mega2560::Board g_board;
autoseal::core::Controller g_controller(g_board.rx(), g_board.tx(),
                                        autoseal::core::ControllerConfig());

void probe_put(size_t at, uint32_t value, uint8_t bytes) {
  for (uint8_t i = 0; i < bytes; ++i) {
    sealfw_probe[at + i] = static_cast<uint8_t>(value >> (8 * i));
  }
}

void record_code_done(void*, const autoseal::core::CodeDone& done) {
  const uint8_t count = sealfw_probe[mega2560::kProbeWriteCount];
  const size_t at = mega2560::kProbeRing +
                    (count % mega2560::kProbeRecords) * mega2560::kProbeRecordSize;
  probe_put(at + mega2560::kProbeRecordIndex, done.index, 4);
  probe_put(at + mega2560::kProbeRecordCode, autoseal::to_value(done.code), 1);
  probe_put(at + mega2560::kProbeRecordTargetX, static_cast<uint32_t>(done.target.x), 4);
  probe_put(at + mega2560::kProbeRecordTargetY, static_cast<uint32_t>(done.target.y), 4);
  probe_put(at + mega2560::kProbeRecordMeasuredX, static_cast<uint32_t>(done.measured_x), 4);
  probe_put(at + mega2560::kProbeRecordMeasuredY, static_cast<uint32_t>(done.measured_y), 4);
  sealfw_probe[mega2560::kProbeWriteCount] = static_cast<uint8_t>(count + 1);
}

}  // namespace

int main() {
  g_board.init();
  g_controller.set_code_done_observer(&record_code_done, nullptr);
  g_controller.boot(g_board.make_session_id(), g_board.reset_cause());
  probe_put(mega2560::kProbeMagic, mega2560::kProbeMagicValue, 2);
  // Timer5 counts CPU cycles (no prescaler) to measure the loop; it wraps every 4.096 ms.
  TCCR5A = 0;
  TCCR5B = _BV(CS50);
  uint16_t loop_max = 0;
  sei();
  for (;;) {
    g_board.service_watchdog();
    const uint16_t start = TCNT5;
    autoseal::core::run_once(g_board, g_controller);
    if (g_board.took_tick()) {
      const uint16_t cycles = static_cast<uint16_t>(TCNT5 - start);
      if (cycles > loop_max) loop_max = cycles;
      probe_put(mega2560::kProbeLoopCyclesLast, cycles, 2);
      probe_put(mega2560::kProbeLoopCyclesMax, loop_max, 2);
      probe_put(mega2560::kProbeMissedTicks, g_board.missed_ticks(), 2);
    }
    g_board.show_state(g_controller.state(), g_controller.ticks());
  }
}
