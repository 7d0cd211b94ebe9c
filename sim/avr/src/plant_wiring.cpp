// The pins between the image and the plant, by firmware/boards/mega2560/pins.h: input pins driven
// from outside (e-stop, encoder channels, the four limit switches from the plant's switch model
// with its bounce and faults, the operator buttons), the H-bridge's direction pins and Timer 4
// PWM read back as a signed drive per axis, the valve and nozzle outputs, and the plant's encoder
// counts emitted as quadrature edges. Not the time loop (avr_machine.cpp) and not the plant's
// physics (sim/plant).
#include <algorithm>

#include "atmega2560.h"

namespace autoseal::sim {

namespace {

using namespace atmega2560;
constexpr uint64_t kEdgeSpacingCycles = 200;  // between two encoder edges in one substep

}  // namespace

// Drives an input pin from outside, as a switch or an encoder does: the level sticks whatever
// the firmware writes to the port.
void drive_input(avr_t* avr, AvrMachine::Irqs& irqs, avr_irq_t* irq, const pins::Pin& pin,
                 uint32_t level) {
  const int port = pin.port - 'A';
  const uint8_t bit = static_cast<uint8_t>(1u << pin.bit);
  const uint8_t value = level ? static_cast<uint8_t>(irqs.external_value[port] | bit)
                              : static_cast<uint8_t>(irqs.external_value[port] & ~bit);
  if ((irqs.external_mask[port] & bit) == 0 || value != irqs.external_value[port]) {
    irqs.external_mask[port] = static_cast<uint8_t>(irqs.external_mask[port] | bit);
    irqs.external_value[port] = value;
    avr_ioport_external_t external{};
    external.name = static_cast<unsigned long>(pin.port) & 0x7F;
    external.mask = irqs.external_mask[port];
    external.value = irqs.external_value[port];
    avr_ioctl(avr, static_cast<uint32_t>(AVR_IOCTL_IOPORT_SET_EXTERNAL(pin.port)), &external);
  }
  avr_raise_irq(irq, level);
}

void AvrMachine::set_estop(bool asserted) {
  estop_asserted_ = asserted;
  drive_input(avr_, *irqs_, irqs_->estop, pins::kEmergencyStop, asserted ? 0 : 1);
}

bool AvrMachine::valve_open() const {
  return (data(kPortA) & (1u << pins::kValve.bit)) != 0;
}

bool AvrMachine::nozzle_down() const {
  return (data(kPortA) & (1u << pins::kNozzleDown.bit)) != 0;
}

void AvrMachine::set_buttons(uint8_t pressed) {
  buttons_ = static_cast<uint8_t>(pressed & 0x07);
  for (int i = 0; i < 3; ++i) {
    // Normally open to GND: a pressed button pulls its pin low.
    drive_input(avr_, *irqs_, irqs_->button[i], irqs_->button_pin[i], ((static_cast<unsigned>(buttons_) >> i) & 1u) ? 0u : 1u);
  }
}

uint8_t AvrMachine::limit_pins() const {
  uint8_t high = 0;
  for (int i = 0; i < kLimitSwitchCount; ++i) {
    if (data(kPinB) & (1u << irqs_->limit_pin[i].bit)) high = static_cast<uint8_t>(high | 1u << i);
  }
  return high;
}

uint8_t AvrMachine::button_pins_low() const {
  uint8_t low = 0;
  for (int i = 0; i < 3; ++i) {
    if ((data(kPinB) & (1u << irqs_->button_pin[i].bit)) == 0) low = static_cast<uint8_t>(low | 1u << i);
  }
  return low;
}

void AvrMachine::drive_switches() {
  for (int i = 0; i < kLimitSwitchCount; ++i) {
    const int8_t level = plant_.limit_input(static_cast<LimitSwitch>(i)) ? 1 : 0;
    if (level == irqs_->limit_level[i]) continue;
    irqs_->limit_level[i] = level;
    drive_input(avr_, *irqs_, irqs_->limit[i], irqs_->limit_pin[i], static_cast<uint32_t>(level));
  }
}

void AvrMachine::read_outputs() {
  const uint8_t port_a = data(kPortA);
  const uint8_t tccr4a = data(kTccr4a);
  const uint32_t top = static_cast<uint32_t>(data(kIcr4) | data(kIcr4 + 1) << 8) + 1;
  const uint16_t ocr[2] = {static_cast<uint16_t>(data(kOcr4a) | data(kOcr4a + 1) << 8),
                           static_cast<uint16_t>(data(kOcr4b) | data(kOcr4b + 1) << 8)};
  const bool connected[2] = {(tccr4a & kCom4a1) != 0, (tccr4a & kCom4b1) != 0};
  const uint8_t forward[2] = {pins::kMotorXIn1.bit, pins::kMotorYIn3.bit};
  const uint8_t reverse[2] = {pins::kMotorXIn2.bit, pins::kMotorYIn4.bit};
  const int pwm_max = plant_.params().motor.pwm_max;
  for (int axis = 0; axis < 2; ++axis) {
    const bool fwd = (port_a >> forward[axis]) & 1u;
    const bool rev = (port_a >> reverse[axis]) & 1u;
    int drive = 0;
    if (connected[axis] && ocr[axis] > 0 && fwd != rev && top > 1) {
      const uint32_t duty = std::min<uint32_t>(ocr[axis], top);
      drive = static_cast<int>((duty * static_cast<uint32_t>(pwm_max) + top / 2) / top);
      if (rev) drive = -drive;
    }
    drive_[axis] = drive;
    plant_.set_drive(static_cast<Axis>(axis), drive);
  }
}

void AvrMachine::drive_encoders() {
  for (int axis = 0; axis < 2; ++axis) {
    const int32_t target = plant_.encoder_count(static_cast<Axis>(axis));
    while (emitted_count_[axis] != target) {
      emitted_count_[axis] += target > emitted_count_[axis] ? 1 : -1;
      const uint8_t state = pins::kQuadratureSequence[emitted_count_[axis] & 3];
      // Gray code: exactly one channel changes; raising both is harmless for the unchanged one.
      drive_input(avr_, *irqs_, irqs_->encoder[axis][0], irqs_->encoder_pin[axis][0], (state >> 1) & 1u);
      drive_input(avr_, *irqs_, irqs_->encoder[axis][1], irqs_->encoder_pin[axis][1], state & 1u);
      if (emitted_count_[axis] != target) run_cycles(kEdgeSpacingCycles);
    }
  }
}

}  // namespace autoseal::sim
