// Minimal ATmega2560 image: motors off at boot, UART0 at 115200 8N1, HELLO on boot and on CONNECT,
// every other request refused with NAK(BAD_STATE). It proves the common/ protocol code links and
// fits the part; the motion core's board support replaces this loop.
#include <avr/io.h>
#include <avr/wdt.h>
#include <stddef.h>
#include <stdint.h>

#include "autoseal/frame.h"
#include "autoseal/messages.h"

extern "C" uint8_t __heap_start;  // first byte after .bss, from the linker script

namespace {

constexpr uint32_t kBaud = 115200;

// The reset cause, saved by the .init3 hook below before anything clears MCUSR.
uint8_t g_mcusr_at_boot __attribute__((section(".noinit")));

void motors_off() {
  // H-bridge enables ENA = PE4 (D2), ENB = PE5 (D3) low; IN1..IN4 = PA0..PA3 (D22..D25) low.
  PORTE = static_cast<uint8_t>(PORTE & ~(_BV(PE4) | _BV(PE5)));
  DDRE = static_cast<uint8_t>(DDRE | _BV(PE4) | _BV(PE5));
  PORTA = static_cast<uint8_t>(PORTA & 0xF0);
  DDRA = static_cast<uint8_t>(DDRA | 0x0F);
}

void uart_init() {
  // U2X mode: UBRR = F_CPU / (8 * baud) - 1 = 16 at 16 MHz (2.1 % error, as the Arduino core).
  UCSR0A = _BV(U2X0);
  const uint16_t ubrr = static_cast<uint16_t>(F_CPU / (8UL * kBaud) - 1);
  UBRR0H = static_cast<uint8_t>(ubrr >> 8);
  UBRR0L = static_cast<uint8_t>(ubrr);
  UCSR0B = _BV(RXEN0) | _BV(TXEN0);
  UCSR0C = _BV(UCSZ01) | _BV(UCSZ00);
}

void uart_write(const uint8_t* data, size_t size) {
  for (size_t i = 0; i < size; ++i) {
    while (!(UCSR0A & _BV(UDRE0))) {
    }
    UDR0 = data[i];
  }
}

autoseal::ResetCause reset_cause() {
  if (g_mcusr_at_boot & _BV(WDRF)) return autoseal::ResetCause::kWatchdog;
  if (g_mcusr_at_boot & _BV(BORF)) return autoseal::ResetCause::kBrownOut;
  if (g_mcusr_at_boot & _BV(EXTRF)) return autoseal::ResetCause::kExternal;
  if (g_mcusr_at_boot & _BV(PORF)) return autoseal::ResetCause::kPowerOn;
  return autoseal::ResetCause::kUnknown;
}

// A per-boot session id from the timer and whatever the SRAM held at power-up.
uint32_t session_id() {
  uint32_t id = 0x9E3779B9u ^ TCNT1;
  const uint8_t* p = &__heap_start;
  for (int i = 0; i < 64; ++i) {
    id = (id ^ p[i]) * 16777619u;
  }
  return id == 0 ? 1 : id;
}

}  // namespace

// Runs before main's stack frame: keep MCUSR and stop a watchdog left running by a reset.
extern "C" void save_reset_cause() __attribute__((naked, used, section(".init3")));
extern "C" void save_reset_cause() {
  g_mcusr_at_boot = MCUSR;
  MCUSR = 0;
  wdt_disable();
}

int main() {
  motors_off();
  uart_init();
  TCCR1B = _BV(CS10);

  autoseal::HelloMsg hello = {};
  hello.protocol_version = autoseal::kProtocolVersion;
  hello.firmware_major = 0;
  hello.firmware_minor = 1;
  hello.firmware_patch = 0;
  hello.session_id = session_id();
  hello.queue_capacity = 1;
  hello.counts_per_step = 480;
  hello.step_um = 1250;
  hello.max_codes_per_frame = autoseal::kMaxCodesPerFrame;
  hello.reset_cause = reset_cause();

  uint8_t seq = 0;
  uint8_t wire[autoseal::kMaxWireFrameSize];
  size_t n = autoseal::encode_message(hello, seq++, wire, sizeof wire);
  uart_write(wire, n);

  autoseal::FrameDecoder decoder;
  for (;;) {
    if (!(UCSR0A & _BV(RXC0))) {
      continue;
    }
    const autoseal::FrameStatus status = decoder.push(UDR0);
    if (status == autoseal::FrameStatus::kPending) {
      continue;
    }
    if (status == autoseal::FrameStatus::kFrame &&
        decoder.type() == static_cast<uint8_t>(autoseal::MessageType::kConnect)) {
      n = autoseal::encode_message(hello, seq++, wire, sizeof wire);
    } else {
      autoseal::NakMsg nak = {};
      nak.session_id = hello.session_id;
      nak.rejected_seq = status == autoseal::FrameStatus::kFrame ? decoder.seq() : 0;
      nak.reason = status == autoseal::FrameStatus::kFrame ? autoseal::NakReason::kBadState
                                                           : autoseal::NakReason::kCorruptFrame;
      nak.next_index = 0;
      n = autoseal::encode_message(nak, seq++, wire, sizeof wire);
    }
    uart_write(wire, n);
  }
}
