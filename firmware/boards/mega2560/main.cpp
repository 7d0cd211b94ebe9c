// sealfw: the autoseal controller on an Arduino Mega 2560. Motors off at boot, then the portable
// core (firmware/core) runs behind the ATmega2560 board, one main loop, interrupts only for bytes,
// encoder edges and the control tick.
#include <avr/interrupt.h>
#include <avr/pgmspace.h>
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
// Kept across resets that keep RAM (the C runtime does not clear .noinit): HELLO reports it.
autoseal::core::ResetCarry g_reset_carry __attribute__((section(".noinit")));
constexpr autoseal::core::ControllerConfig kConfig{};
// Zero-initialized (.bss): not part of the controller's initial image in flash.
autoseal::core::ControllerStorage g_controller_storage;
// The controller's head, computed at compile time and kept in flash; main() copies it into the
// controller before anything else. Only the head: the controller's ResetState is all zero, and
// an initial image of the whole object (.data) would carry its ~300 zero bytes in flash too.
constexpr autoseal::core::ControllerHead kControllerHead PROGMEM(
    mega2560::g_serial_rx, mega2560::g_serial_tx, g_controller_storage, kConfig);
// The controller's bytes, all zero at start-up (.bss: the slot's initializer is a zero byte).
union ControllerSlot {
  constexpr ControllerSlot() : blank() {}
  uint8_t blank;
  autoseal::core::Controller controller;
};
ControllerSlot g_controller_slot;
autoseal::core::Controller& g_controller = g_controller_slot.controller;

// Little-endian; shifts by a constant, as a shift by a variable is a bit-by-bit loop on the AVR.
__attribute__((noinline)) void probe_put(size_t at, uint32_t value, uint8_t bytes) {
  for (uint8_t i = 0; i < bytes; ++i) {
    sealfw_probe[at + i] = static_cast<uint8_t>(value);
    value >>= 8;
  }
}

// The probe's record is CodeDone's first bytes as the AVR lays them out (1-byte alignment,
// little-endian): one copy.
using autoseal::core::CodeDone;
static_assert(offsetof(CodeDone, index) == mega2560::kProbeRecordIndex &&
                  offsetof(CodeDone, code) == mega2560::kProbeRecordCode &&
                  offsetof(CodeDone, target) == mega2560::kProbeRecordTargetX &&
                  offsetof(CodeDone, target) + 4 == mega2560::kProbeRecordTargetY &&
                  offsetof(CodeDone, measured_x) == mega2560::kProbeRecordMeasuredX &&
                  offsetof(CodeDone, measured_y) == mega2560::kProbeRecordMeasuredY &&
                  sizeof(CodeDone::measured_y) + mega2560::kProbeRecordMeasuredY ==
                      mega2560::kProbeRecordSize,
              "the probe's record is CodeDone's first bytes");

void record_code_done(void*, const CodeDone& done) {
  const uint8_t count = sealfw_probe[mega2560::kProbeWriteCount];
  const size_t at = mega2560::kProbeRing +
                    (count % mega2560::kProbeRecords) * mega2560::kProbeRecordSize;
  const uint8_t* record = reinterpret_cast<const uint8_t*>(&done);
  for (uint8_t i = 0; i < mega2560::kProbeRecordSize; ++i) sealfw_probe[at + i] = record[i];
  sealfw_probe[mega2560::kProbeWriteCount] = static_cast<uint8_t>(count + 1);
}

// The controller through a pointer the compiler cannot take for a constant: its members are then
// reached at displacements from a pointer register (2-byte ldd/std) instead of at absolute
// addresses (4-byte lds/sts), which makes the image smaller.
autoseal::core::Controller& controller() {
  autoseal::core::Controller* c = &g_controller;
  asm("" : "+r"(c));
  return *c;
}

}  // namespace

// One function for the control period so the simavr harness can time it by its symbol (probe.h).
extern "C" __attribute__((noinline, used)) bool sealfw_control_pass() {
  return autoseal::core::run_control_tick(g_board, controller());
}

int main() {
  autoseal::core::ControllerHead& head = g_controller;
  memcpy_P(&head, &kControllerHead, sizeof head);
  g_board.init();
  g_controller.set_code_done_observer(&record_code_done, nullptr);
  g_controller.use_reset_carry(&g_reset_carry);
  autoseal::core::load_settings(g_board, g_controller);
  g_controller.boot(g_board.make_session_id(), g_board.reset_cause());
  probe_put(mega2560::kProbeMagic, mega2560::kProbeMagicValue, 2);
  sei();
  for (;;) {
    g_board.service_watchdog();
    if (sealfw_control_pass()) {
      probe_put(mega2560::kProbeMissedTicks, g_board.missed_ticks(), 2);
    } else {
      // The protocol's step only in a pass without a control period: no pass carries both (a
      // STATUS's framing alone is some 10,000 cycles), so none is longer than a period, and the
      // control work never waits behind the protocol's in the same pass.
      autoseal::core::run_protocol(g_board, controller());
    }
    g_board.show_state(g_controller.state(), g_controller.ticks());
  }
}
