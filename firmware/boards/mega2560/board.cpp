#include "board.h"

#include <avr/eeprom.h>
#include <avr/interrupt.h>
#include <avr/io.h>
#include <avr/wdt.h>
#include <util/atomic.h>

#include "autoseal/core/controller_config.h"
#include "pins.h"

namespace autoseal {
namespace mega2560 {

namespace {

// Register access by the port letters of pins.h, folded to single instructions at compile time.
template <char P>
struct Port;
template <>
struct Port<'A'> {
  static volatile uint8_t& out() { return PORTA; }
  static volatile uint8_t& dir() { return DDRA; }
  static volatile uint8_t& in() { return PINA; }
};
template <>
struct Port<'B'> {
  static volatile uint8_t& out() { return PORTB; }
  static volatile uint8_t& dir() { return DDRB; }
  static volatile uint8_t& in() { return PINB; }
};
template <>
struct Port<'D'> {
  static volatile uint8_t& out() { return PORTD; }
  static volatile uint8_t& dir() { return DDRD; }
  static volatile uint8_t& in() { return PIND; }
};
template <>
struct Port<'E'> {
  static volatile uint8_t& out() { return PORTE; }
  static volatile uint8_t& dir() { return DDRE; }
  static volatile uint8_t& in() { return PINE; }
};
template <>
struct Port<'H'> {
  static volatile uint8_t& out() { return PORTH; }
  static volatile uint8_t& dir() { return DDRH; }
  static volatile uint8_t& in() { return PINH; }
};

constexpr uint8_t mask(const Pin& pin) { return static_cast<uint8_t>(1u << pin.bit); }

#define PIN_PORT(pin) Port<(pin).port>

template <typename P>
void write(uint8_t bits, bool high) {
  if (high) {
    P::out() = static_cast<uint8_t>(P::out() | bits);
  } else {
    P::out() = static_cast<uint8_t>(P::out() & ~bits);
  }
}

template <typename P>
void make_output_low(uint8_t bits) {
  write<P>(bits, false);
  P::dir() = static_cast<uint8_t>(P::dir() | bits);
}

// Quadrature decoding. The table is the rule, indexed (old state << 2 | new state), states as
// pins.h's sequence (A << 1 | B): +1 or -1 for a step, 0 for no change and for the impossible
// double step (both channels at once).
// Bit tests, not shifts: with the bits constant, two skips and two loads on the AVR.
__attribute__((always_inline)) inline uint8_t quadrature_state(uint8_t pins, uint8_t a_bit,
                                                               uint8_t b_bit) {
  uint8_t state = 0;
  if ((pins & static_cast<uint8_t>(1u << a_bit)) != 0) state = 2;
  if ((pins & static_cast<uint8_t>(1u << b_bit)) != 0) state = static_cast<uint8_t>(state | 1);
  return state;
}

constexpr int8_t kQuadratureDelta[16] = {0, -1, 1, 0, 1, 0, 0, -1, -1, 0, 0, 1, 0, 1, -1, 0};

// What the ISRs compute instead of reading the table (no pointer, so fewer registers to save): a
// state's place in the cycle (the Gray code A, B as a number 0..3), and the table's delta from
// the step between two places modulo 4.
constexpr uint8_t quadrature_place(uint8_t state) {
  return static_cast<uint8_t>(state ^ static_cast<uint8_t>(state >> 1));
}
constexpr int8_t quadrature_delta(uint8_t step) { return step == 1 ? -1 : (step == 3 ? 1 : 0); }
constexpr bool places_match_table(uint8_t index) {
  return index == 16 ||
         (quadrature_delta(static_cast<uint8_t>(
              (quadrature_place(static_cast<uint8_t>(index & 3)) -
               quadrature_place(static_cast<uint8_t>(index >> 2))) & 3)) ==
              kQuadratureDelta[index] &&
          places_match_table(static_cast<uint8_t>(index + 1)));
}
static_assert(places_match_table(0), "the ISRs' rule is the quadrature table");

// One encoder edge: the axis's place now, and the count moved by the step from the last one.
__attribute__((always_inline)) inline void count_edge(uint8_t state, volatile uint8_t& place,
                                                      volatile int16_t& edges) {
  const uint8_t now = quadrature_place(state);
  const uint8_t step = static_cast<uint8_t>((now - place) & 3);
  place = now;
  if (step == 1) edges = static_cast<int16_t>(edges - 1);
  if (step == 3) edges = static_cast<int16_t>(edges + 1);
}

static_assert(kMotorXIn1.port == 'A' && kMotorXIn2.port == 'A' && kMotorYIn3.port == 'A' &&
                  kMotorYIn4.port == 'A',
              "direction pins share PORTA");
static_assert(kMotorXEnable.port == 'H' && kMotorXEnable.bit == 3, "ENA must be OC4A (PH3)");
static_assert(kMotorYEnable.port == 'H' && kMotorYEnable.bit == 4, "ENB must be OC4B (PH4)");
static_assert(kEncoderXA.port == 'E' && kEncoderXB.port == 'E', "X encoder on INT4/INT5");
static_assert(kEncoderYA.port == 'D' && kEncoderYB.port == 'D', "Y encoder on INT2/INT3");
static_assert(kEmergencyStop.port == 'D' && kEmergencyStop.bit == 0, "e-stop on INT0 (PD0)");
static_assert(kNozzleDown.port == 'A', "set_nozzle's sbi/cbi on PORTA cannot undo an ISR's cut");
// PINB read once gives limit_switch_bit()s and (inverted) the kButton* bits.
constexpr bool limit_on_pcint0(const Pin& pin, LimitSwitchId id) {
  return pin.port == 'B' && mask(pin) == limit_switch_bit(id);
}
static_assert(limit_on_pcint0(kLimitXMin, LimitSwitchId::kXMin) &&
                  limit_on_pcint0(kLimitXMax, LimitSwitchId::kXMax) &&
                  limit_on_pcint0(kLimitYMin, LimitSwitchId::kYMin) &&
                  limit_on_pcint0(kLimitYMax, LimitSwitchId::kYMax),
              "limit switches on PB0..PB3 (PCINT0..3) in LimitSwitchId order");
static_assert(kLimitMaskPortB == (mask(kLimitXMin) | mask(kLimitXMax) | mask(kLimitYMin) |
                                  mask(kLimitYMax)),
              "kLimitMaskPortB is the four switches");
constexpr bool button_on_portb(const Pin& pin, uint8_t button_bit) {
  return pin.port == 'B' && (mask(pin) >> kButtonShiftPortB) == button_bit;
}
static_assert(button_on_portb(kButtonCycleStartPin, core::kButtonCycleStart) &&
                  button_on_portb(kButtonFeedHoldPin, core::kButtonFeedHold) &&
                  button_on_portb(kButtonAbortPin, core::kButtonAbort),
              "buttons on PB4..PB6 in kButton* order");
static_assert(kButtonMaskPortB == (mask(kButtonCycleStartPin) | mask(kButtonFeedHoldPin) |
                                   mask(kButtonAbortPin)),
              "kButtonMaskPortB is the three buttons");
static_assert(kStatusLed.port == 'B' && (mask(kStatusLed) & (kLimitMaskPortB | kButtonMaskPortB)) == 0,
              "the LED shares PORTB with the inputs, on its own bit");

// The ISRs count in 16 bits (cheap to save and add); the main loop widens them to 32 bits. It
// reads far more often than 32768 edges can pass (a few seconds at full speed), so no wrap is lost.
volatile int16_t g_edges_x;
volatile int16_t g_edges_y;
int32_t g_count_x;  // main loop only
int32_t g_count_y;
int16_t g_seen_x;
int16_t g_seen_y;
volatile uint8_t g_place_x;  // ISR-owned: quadrature_place of the last edge's state
volatile uint8_t g_place_y;
volatile uint8_t g_tick_pending;
volatile uint16_t g_missed_ticks;
volatile uint16_t g_serial_rx_overruns;      // UART data overrun (DOR) or RX ring full
volatile uint16_t g_serial_rx_frame_errors;  // UART frame error (FE): bad stop bit
// Hard limits. g_limit_cut: the armed switches the drive points toward (set_drive keeps it); the
// pin-change interrupt cuts both motors when one of them reads pressed, clears it and adds the
// switch to g_limit_trips, which take_limit_trips() hands to the core, and to g_limit_held: the
// tripped switches set_drive() drives toward no more until a command no longer points toward
// them (bounce cannot turn the motors back on before the core has seen the trip).
volatile uint8_t g_limit_cut;
volatile uint8_t g_limit_trips;
volatile uint8_t g_limit_held;
uint8_t g_limits_armed = kLimitMaskPortB;  // main loop only; every switch until the core says

// Both H-bridge channels off: PWM outputs disconnected, enables and direction pins low. For the
// interrupts (e-stop, limit switches), so always inlined: a call would save more registers.
__attribute__((always_inline)) inline void cut_both_motors() {
  TCCR4A = static_cast<uint8_t>(TCCR4A & ~(_BV(COM4A1) | _BV(COM4B1)));
  PORTH = static_cast<uint8_t>(PORTH & ~(mask(kMotorXEnable) | mask(kMotorYEnable)));
  PORTA = static_cast<uint8_t>(PORTA & ~(mask(kMotorXIn1) | mask(kMotorXIn2) | mask(kMotorYIn3) |
                                         mask(kMotorYIn4)));
}

// The switches a drive command points toward: +X at X-max, -X at X-min, and so on.
inline uint8_t limits_toward(int16_t x, int16_t y) {
  uint8_t toward = 0;
  if (x > 0) toward = static_cast<uint8_t>(toward | limit_switch_bit(LimitSwitchId::kXMax));
  if (x < 0) toward = static_cast<uint8_t>(toward | limit_switch_bit(LimitSwitchId::kXMin));
  if (y > 0) toward = static_cast<uint8_t>(toward | limit_switch_bit(LimitSwitchId::kYMax));
  if (y < 0) toward = static_cast<uint8_t>(toward | limit_switch_bit(LimitSwitchId::kYMin));
  return toward;
}

}  // namespace

core::SerialRx g_serial_rx;
core::SerialTx g_serial_tx;

}  // namespace mega2560
}  // namespace autoseal

using namespace autoseal::mega2560;

extern "C" uint8_t __heap_start;  // first byte after .bss: RAM the runtime did not touch

// MCUSR as it was at reset; .noinit so the C runtime does not clear it after .init3 saved it.
uint8_t g_mcusr_at_boot __attribute__((section(".noinit")));

// Runs before the C runtime: keep MCUSR and stop a watchdog a watchdog reset left running (it
// would reset the part again within 15 ms). Motors are already off: every pin is an input.
extern "C" void autoseal_save_reset_cause() __attribute__((naked, used, section(".init3")));
extern "C" void autoseal_save_reset_cause() {
  g_mcusr_at_boot = MCUSR;
  MCUSR = 0;
  wdt_disable();
}

// --- interrupt handlers: they move bytes, count edges and set flags, nothing else ---------------

ISR(USART0_RX_vect) {
  const uint8_t status = UCSR0A;
  const uint8_t byte = UDR0;
  // A byte with an error is dropped; each loss is counted once, under its cause (STATUS; the
  // counts wrap at 65536).
  if ((status & _BV(FE0)) != 0) {
    g_serial_rx_frame_errors = static_cast<uint16_t>(g_serial_rx_frame_errors + 1);
  } else if ((status & _BV(DOR0)) != 0 || !g_serial_rx.push(byte)) {
    g_serial_rx_overruns = static_cast<uint16_t>(g_serial_rx_overruns + 1);
  }
}

ISR(USART0_UDRE_vect) {
  uint8_t byte;
  if (g_serial_tx.pop(&byte)) {
    UDR0 = byte;
  } else {
    UCSR0B = static_cast<uint8_t>(UCSR0B & ~_BV(UDRIE0));
  }
}

ISR(TIMER1_COMPA_vect) {
  if (g_tick_pending) {
    g_missed_ticks = static_cast<uint16_t>(g_missed_ticks + 1);
  }
  g_tick_pending = 1;
}

ISR(INT4_vect) {
  count_edge(quadrature_state(PINE, kEncoderXA.bit, kEncoderXB.bit), g_place_x, g_edges_x);
}
ISR(INT5_vect, ISR_ALIASOF(INT4_vect));

ISR(INT3_vect) {
  count_edge(quadrature_state(PIND, kEncoderYA.bit, kEncoderYB.bit), g_place_y, g_edges_y);
}
ISR(INT2_vect, ISR_ALIASOF(INT3_vect));

// The one handler that does more than count or flag: safety. An e-stop press cuts both H-bridge
// channels within a few cycles, wherever the main loop is; the core latches FAULT at its next
// control period, and set_drive() keeps the motors off while the input stays low.
ISR(INT0_vect) {
  if ((PIN_PORT(kEmergencyStop)::in() & mask(kEmergencyStop)) == 0) {
    cut_both_motors();
  }
}

// Safety too: an armed limit switch that opens (reads high: pressed, or its wire broke) while its
// axis drives toward it cuts both H-bridge channels at once, as the e-stop does. A press while the
// axis stands still or moves away changes nothing here (the core sees it in limit_switches()).
// Bounce interrupts again on every edge; only the first high reading finds a switch in g_limit_cut.
ISR(PCINT0_vect) {
  const uint8_t hit = static_cast<uint8_t>(PINB & g_limit_cut);
  if (hit != 0) {
    cut_both_motors();
    g_limit_cut = 0;
    g_limit_trips = static_cast<uint8_t>(g_limit_trips | hit);
    g_limit_held = static_cast<uint8_t>(g_limit_held | hit);
  }
}

namespace autoseal {
namespace mega2560 {

void Board::init() {
  // Motors off before anything else: enables and direction pins driven low.
  make_output_low<PIN_PORT(kMotorXEnable)>(
      static_cast<uint8_t>(mask(kMotorXEnable) | mask(kMotorYEnable)));
  make_output_low<PIN_PORT(kMotorXIn1)>(static_cast<uint8_t>(
      mask(kMotorXIn1) | mask(kMotorXIn2) | mask(kMotorYIn3) | mask(kMotorYIn4)));
  make_output_low<PIN_PORT(kValve)>(mask(kValve));
  make_output_low<PIN_PORT(kStatusLed)>(mask(kStatusLed));
  make_output_low<PIN_PORT(kNozzleDown)>(mask(kNozzleDown));  // nozzle up
  write<PIN_PORT(kEmergencyStop)>(mask(kEmergencyStop), true);  // input with pull-up

  // Limit switches and buttons: inputs with pull-ups; pin-change interrupts on the switches only
  // (the buttons are polled and debounced by the core).
  write<PIN_PORT(kLimitXMin)>(static_cast<uint8_t>(kLimitMaskPortB | kButtonMaskPortB), true);
  PCMSK0 = kLimitMaskPortB;
  PCIFR = _BV(PCIF0);
  PCICR = _BV(PCIE0);

  // Encoders: inputs with pull-ups (open-collector encoders), any-edge interrupts INT2..INT5.
  write<PIN_PORT(kEncoderXA)>(static_cast<uint8_t>(mask(kEncoderXA) | mask(kEncoderXB)), true);
  write<PIN_PORT(kEncoderYA)>(static_cast<uint8_t>(mask(kEncoderYA) | mask(kEncoderYB)), true);
  EICRA = _BV(ISC00) | _BV(ISC20) | _BV(ISC30);  // any edge on INT0 (e-stop), INT2, INT3
  EICRB = _BV(ISC40) | _BV(ISC50);
  g_place_x = quadrature_place(quadrature_state(PINE, kEncoderXA.bit, kEncoderXB.bit));
  g_place_y = quadrature_place(quadrature_state(PIND, kEncoderYA.bit, kEncoderYB.bit));
  EIFR = _BV(INTF0) | _BV(INTF2) | _BV(INTF3) | _BV(INTF4) | _BV(INTF5);
  EIMSK = _BV(INT0) | _BV(INT2) | _BV(INT3) | _BV(INT4) | _BV(INT5);

  // Timer4: fast PWM, TOP = ICR4 (mode 14), no prescaler: 25 kHz. Outputs connect on demand.
  TCCR4A = _BV(WGM41);
  TCCR4B = _BV(WGM43) | _BV(WGM42) | _BV(CS40);
  ICR4 = kPwmTop;
  OCR4A = 0;
  OCR4B = 0;

  // Timer1: CTC at 1 kHz (16 MHz / 64 / 250), the control tick.
  TCCR1A = 0;
  TCCR1B = _BV(WGM12) | _BV(CS11) | _BV(CS10);
  OCR1A = static_cast<uint16_t>(kCpuHz / 64 / 1000 - 1);
  TIMSK1 = _BV(OCIE1A);

  // UART0, 8N1. U2X: UBRR = F_CPU / (8 * baud) - 1 = 16 (2.1 % error, as the Arduino core).
  UCSR0A = _BV(U2X0);
  const uint16_t ubrr = static_cast<uint16_t>(kCpuHz / (8UL * kSerialBaud) - 1);
  UBRR0H = static_cast<uint8_t>(ubrr >> 8);
  UBRR0L = static_cast<uint8_t>(ubrr);
  UCSR0C = _BV(UCSZ01) | _BV(UCSZ00);
  UCSR0B = _BV(RXEN0) | _BV(TXEN0) | _BV(RXCIE0);

  // ADC on for the session id's noise (AVcc reference, /128).
  ADMUX = _BV(REFS0);
  ADCSRA = _BV(ADEN) | _BV(ADPS2) | _BV(ADPS1) | _BV(ADPS0);

  // A hung main loop resets the part; every pin then floats as an input, and the wiring's
  // pull-downs on ENA/ENB keep the motors off (docs/wiring.md).
  wdt_enable(WDTO_60MS);
}

ResetCause Board::reset_cause() const {
  if (g_mcusr_at_boot & _BV(WDRF)) return ResetCause::kWatchdog;
  if (g_mcusr_at_boot & _BV(BORF)) return ResetCause::kBrownOut;
  if (g_mcusr_at_boot & _BV(EXTRF)) return ResetCause::kExternal;
  if (g_mcusr_at_boot & _BV(PORF)) return ResetCause::kPowerOn;
  return ResetCause::kUnknown;
}

uint32_t Board::make_session_id() {
  uint32_t* const boot_counter = reinterpret_cast<uint32_t*>(0);
  const uint32_t boots = eeprom_read_dword(boot_counter) + 1;
  eeprom_update_dword(boot_counter, boots);

  uint32_t id = 2166136261u ^ boots;
  auto mix = [&id](uint8_t byte) { id = (id ^ byte) * 16777619u; };
  const uint8_t* ram = &__heap_start;
  for (uint8_t i = 0; i < 128; ++i) {
    mix(ram[i]);
  }
  for (uint8_t i = 0; i < 8; ++i) {
    ADCSRA = static_cast<uint8_t>(ADCSRA | _BV(ADSC));
    while (ADCSRA & _BV(ADSC)) {
    }
    mix(ADCL);
    (void)ADCH;
  }
  mix(static_cast<uint8_t>(boots >> 8));
  return id == 0 ? 1 : id;
}

bool Board::take_tick() {
  bool due = false;
  ATOMIC_BLOCK(ATOMIC_RESTORESTATE) {
    due = g_tick_pending != 0;
    g_tick_pending = 0;
  }
  return due;
}

namespace {

__attribute__((noinline)) int32_t widen(volatile int16_t& edges, int16_t& seen, int32_t& count) {
  int16_t now;
  ATOMIC_BLOCK(ATOMIC_RESTORESTATE) { now = edges; }
  count += static_cast<int16_t>(static_cast<uint16_t>(now) - static_cast<uint16_t>(seen));
  seen = now;
  return count;
}

}  // namespace

int32_t Board::encoder_x() { return widen(g_edges_x, g_seen_x, g_count_x); }
int32_t Board::encoder_y() { return widen(g_edges_y, g_seen_y, g_count_y); }

bool Board::estop_asserted() {
  return (PIN_PORT(kEmergencyStop)::in() & mask(kEmergencyStop)) == 0;
}

namespace {

uint16_t duty_of(int16_t drive) {
  const uint16_t magnitude = static_cast<uint16_t>(drive < 0 ? -drive : drive);
  const uint16_t clamped = magnitude > core::kPwmMax ? static_cast<uint16_t>(core::kPwmMax) : magnitude;
  // clamped * kPwmTop / kPwmMax with a multiply and a shift: no division in the control path.
  constexpr uint32_t kScaleQ8 = ((static_cast<uint32_t>(kPwmTop) << 8) + core::kPwmMax / 2) / core::kPwmMax;
  static_assert((core::kPwmMax * kScaleQ8 + 128) >> 8 == kPwmTop, "full drive is full duty");
  return static_cast<uint16_t>((clamped * kScaleQ8 + 128) >> 8);
}

// One H-bridge channel: direction pins, then the enable's PWM; 0 disconnects the PWM output and
// holds the enable low, so "off" has no one-cycle spikes.
void drive_axis(int16_t drive, uint8_t forward_bit, uint8_t reverse_bit, volatile uint16_t& ocr,
                uint8_t com_bit, uint8_t enable_bit) {
  const uint8_t both = static_cast<uint8_t>(forward_bit | reverse_bit);
  if (drive == 0) {
    TCCR4A = static_cast<uint8_t>(TCCR4A & ~com_bit);
    PORTH = static_cast<uint8_t>(PORTH & ~enable_bit);
    PORTA = static_cast<uint8_t>(PORTA & ~both);
    ocr = 0;
    return;
  }
  const uint8_t dir = drive > 0 ? forward_bit : reverse_bit;
  PORTA = static_cast<uint8_t>((PORTA & ~both) | dir);
  ocr = duty_of(drive);
  TCCR4A = static_cast<uint8_t>(TCCR4A | com_bit);
}

}  // namespace

void Board::set_drive(int16_t x, int16_t y) {
  // While the e-stop is pressed nothing turns a motor on, even a control period that sampled the
  // input just before the press. Nor toward an armed limit switch that reads pressed (it counts
  // as tripped, as if its interrupt had come just after this call) or that tripped since the
  // last command that did not point toward it (a bouncing contact reads closed now and then):
  // both motors stay off. Atomic against both interrupts, so their cut cannot be undone by a
  // read-modify-write of TCCR4A or PORTH half way through, and g_limit_cut always matches the
  // drive that is on.
  ATOMIC_BLOCK(ATOMIC_RESTORESTATE) {
    const uint8_t cut = static_cast<uint8_t>(g_limits_armed & limits_toward(x, y));
    const uint8_t pressed = static_cast<uint8_t>(PINB & cut);
    if (pressed != 0) {
      g_limit_trips = static_cast<uint8_t>(g_limit_trips | pressed);
    }
    const uint8_t held = static_cast<uint8_t>((g_limit_held | pressed) & cut);
    g_limit_held = held;
    if (held != 0 || estop_asserted()) {
      x = 0;
      y = 0;
      g_limit_cut = 0;
    } else {
      g_limit_cut = cut;
    }
    drive_axis(x, mask(kMotorXIn1), mask(kMotorXIn2), OCR4A, _BV(COM4A1), mask(kMotorXEnable));
    drive_axis(y, mask(kMotorYIn3), mask(kMotorYIn4), OCR4B, _BV(COM4B1), mask(kMotorYEnable));
  }
}

void Board::set_valve(bool open) { write<PIN_PORT(kValve)>(mask(kValve), open); }

uint8_t Board::limit_switches() { return static_cast<uint8_t>(PINB & kLimitMaskPortB); }

uint8_t Board::take_limit_trips() {
  uint8_t trips;
  ATOMIC_BLOCK(ATOMIC_RESTORESTATE) {
    trips = g_limit_trips;
    g_limit_trips = 0;
  }
  return trips;
}

uint8_t Board::buttons() {
  return static_cast<uint8_t>(static_cast<uint8_t>(~PINB & kButtonMaskPortB) >> kButtonShiftPortB);
}

void Board::set_nozzle(bool down) { write<PIN_PORT(kNozzleDown)>(mask(kNozzleDown), down); }

// A disarmed switch stops cutting at once; a newly armed one cuts from the next set_drive(),
// which the control tick calls right after this (it computes the cut from the drive it sets).
void Board::arm_limits(uint8_t switches) {
  g_limits_armed = static_cast<uint8_t>(switches & kLimitMaskPortB);
  ATOMIC_BLOCK(ATOMIC_RESTORESTATE) { g_limit_cut = static_cast<uint8_t>(g_limit_cut & switches); }
}

bool Board::eeprom_ready() { return eeprom_is_ready(); }
uint8_t Board::eeprom_read(uint16_t address) {
  return eeprom_read_byte(reinterpret_cast<const uint8_t*>(address));
}
// eeprom_ready() came first, so avr-libc's wait for the previous write is over at once.
void Board::eeprom_write(uint16_t address, uint8_t value) {
  eeprom_write_byte(reinterpret_cast<uint8_t*>(address), value);
}

void Board::kick_tx() {
  ATOMIC_BLOCK(ATOMIC_RESTORESTATE) { UCSR0B = static_cast<uint8_t>(UCSR0B | _BV(UDRIE0)); }
}

core::SerialRx& Board::rx() { return g_serial_rx; }
core::SerialTx& Board::tx() { return g_serial_tx; }

void Board::service_watchdog() { wdt_reset(); }

void Board::show_state(ControllerState state, uint32_t ticks) {
  // Blink periods are powers of two of the 1 ms tick: a shift, no division on the AVR.
  bool on = false;
  switch (state) {
    case ControllerState::kIdle: on = (ticks >> 9) & 1u; break;  // ~1 Hz
    case ControllerState::kRunning:
    case ControllerState::kHoming:
    case ControllerState::kMoving:
    case ControllerState::kJogging: on = true; break;
    case ControllerState::kStopping:
    case ControllerState::kHold: on = (ticks >> 7) & 1u; break;   // ~4 Hz
    case ControllerState::kFault: on = (ticks >> 5) & 1u; break;  // ~16 Hz
  }
  write<PIN_PORT(kStatusLed)>(mask(kStatusLed), on);
}

uint16_t Board::uart_overruns() {
  uint16_t v;
  ATOMIC_BLOCK(ATOMIC_RESTORESTATE) { v = g_serial_rx_overruns; }
  return v;
}

uint16_t Board::uart_frame_errors() {
  uint16_t v;
  ATOMIC_BLOCK(ATOMIC_RESTORESTATE) { v = g_serial_rx_frame_errors; }
  return v;
}

uint16_t Board::missed_ticks() const {
  uint16_t v;
  ATOMIC_BLOCK(ATOMIC_RESTORESTATE) { v = g_missed_ticks; }
  return v;
}

}  // namespace mega2560
}  // namespace autoseal
