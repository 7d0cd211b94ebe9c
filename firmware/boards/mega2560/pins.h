// The Arduino Mega 2560 pin map of the autoseal controller: the one place that says which pin
// does what. Used by the board support (board.cpp) and by the simavr harness (sim/), so the
// simulated wiring is the real wiring. Plain C++14, no <avr/...>. Shown in docs/wiring.md.
#ifndef AUTOSEAL_BOARDS_MEGA2560_PINS_H
#define AUTOSEAL_BOARDS_MEGA2560_PINS_H

#include <stdint.h>

namespace autoseal {
namespace mega2560 {

struct Pin {
  char port;        // AVR port letter: 'A' is PORTA/PINA/DDRA
  uint8_t bit;      // bit in that port
  uint8_t arduino;  // the number printed on the Mega's header
};

// H-bridge (L298N style). Enables carry the PWM (Timer4, fast PWM, TOP = ICR4).
constexpr Pin kMotorXEnable = {'H', 3, 6};   // ENA, OC4A
constexpr Pin kMotorYEnable = {'H', 4, 7};   // ENB, OC4B
constexpr Pin kMotorXIn1 = {'A', 0, 22};     // IN1: high = forward (+X)
constexpr Pin kMotorXIn2 = {'A', 1, 23};     // IN2: high = reverse
constexpr Pin kMotorYIn3 = {'A', 2, 24};     // IN3: high = forward (+Y)
constexpr Pin kMotorYIn4 = {'A', 3, 25};     // IN4: high = reverse

// Quadrature encoders on external-interrupt pins, any-edge interrupts on both channels (x4).
constexpr Pin kEncoderXA = {'E', 4, 2};   // INT4
constexpr Pin kEncoderXB = {'E', 5, 3};   // INT5
constexpr Pin kEncoderYA = {'D', 3, 18};  // INT3
constexpr Pin kEncoderYB = {'D', 2, 19};  // INT2

constexpr Pin kValve = {'A', 4, 26};      // dispense valve driver input: high = open
// Internal pull-up; the e-stop's contact pulls it to GND when pressed: low = pressed (active low).
// On INT0 so its interrupt cuts both motors at once, whatever the main loop is doing.
constexpr Pin kEmergencyStop = {'D', 0, 21};
constexpr Pin kStatusLed = {'B', 7, 13};  // the Mega's on-board LED
// Nozzle-lift actuator driver input: high = nozzle down (on the bead). Low, and floating while the
// MCU is in reset (a pull-down on the driver input, docs/wiring.md), = up: the spring lifts it.
constexpr Pin kNozzleDown = {'A', 5, 27};

// Limit switches, normally closed to GND, internal pull-up: closed (not pressed) reads low; pressed
// opens the contact and the pull-up reads high, and so does a broken wire (fail safe). PB0..PB3 are
// PCINT0..PCINT3: any change interrupts (PCINT0_vect), so a press cuts both motors in the
// interrupt. Bit n of PINB is LimitSwitchId n (messages.h), so one read gives limit_switch_bit()s.
// (D50..D53 are also the SPI/ICSP pins; the firmware does not use SPI.)
constexpr Pin kLimitXMin = {'B', 0, 53};  // PCINT0; also the X home switch
constexpr Pin kLimitXMax = {'B', 1, 52};  // PCINT1
constexpr Pin kLimitYMin = {'B', 2, 51};  // PCINT2; also the Y home switch
constexpr Pin kLimitYMax = {'B', 3, 50};  // PCINT3
constexpr uint8_t kLimitMaskPortB = 0x0F;  // the four switches' bits in PINB / PCMSK0

// Operator buttons, normally open to GND, internal pull-up: pressed reads low. Polled every control
// period (no interrupt; the core debounces). Bit 4 + n of PINB is kButton* bit n (core/board.h).
constexpr Pin kButtonCycleStartPin = {'B', 4, 10};  // cycle start / resume
constexpr Pin kButtonFeedHoldPin = {'B', 5, 11};
constexpr Pin kButtonAbortPin = {'B', 6, 12};
constexpr uint8_t kButtonShiftPortB = 4;
constexpr uint8_t kButtonMaskPortB = 0x70;

constexpr uint32_t kCpuHz = 16000000UL;
constexpr uint32_t kPwmHz = 25000;  // above hearing
constexpr uint16_t kPwmTop = static_cast<uint16_t>(kCpuHz / kPwmHz - 1);  // ICR4 = 639
constexpr uint32_t kSerialBaud = 115200;

// Quadrature state (A << 1 | B) for encoder count c is kQuadratureSequence[c & 3]: channel A leads
// B when the axis moves forward (count rising).
constexpr uint8_t kQuadratureSequence[4] = {0x0, 0x2, 0x3, 0x1};

}  // namespace mega2560
}  // namespace autoseal

#endif  // AUTOSEAL_BOARDS_MEGA2560_PINS_H
