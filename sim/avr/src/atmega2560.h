// What the parts of AvrMachine share about the simulated ATmega2560: the data-space addresses of
// the registers the harness reads, the encoder interrupts' vector numbers, the simavr handles of
// the wired pins (AvrMachine::Irqs: e-stop, encoders, limit switches, buttons) and drive_input(),
// which drives an input pin from outside.
// Private to sim/avr/src; not the firmware's own register definitions (avr-libc has those).
#pragma once

#include <cstddef>
#include <cstdint>

extern "C" {
#include <avr_eeprom.h>
#include <avr_extint.h>
#include <avr_ioport.h>
#include <avr_uart.h>
#include <sim_avr.h>
#include <sim_elf.h>
#include <sim_io.h>
#include <sim_irq.h>
}

#include "autoseal/sim/avr_machine.h"
#include "pins.h"

namespace autoseal::sim {

namespace pins = autoseal::mega2560;

namespace atmega2560 {

inline constexpr uint32_t kCpuHz = pins::kCpuHz;

// Data-space addresses of the registers the harness reads (ATmega2560 datasheet, register
// summary; the same numbers as avr-libc's iomxx0_1.h).
inline constexpr uint16_t kPortA = 0x22;
inline constexpr uint16_t kPinB = 0x23;
inline constexpr uint16_t kTccr4a = 0xA0;
inline constexpr uint16_t kIcr4 = 0xA6;
inline constexpr uint16_t kOcr4a = 0xA8;
inline constexpr uint16_t kOcr4b = 0xAA;
inline constexpr uint8_t kCom4a1 = 1u << 7;
inline constexpr uint8_t kCom4b1 = 1u << 5;
inline constexpr uint16_t kRamStart = 0x200;
inline constexpr size_t kEepromSize = 4096;       // E2END + 1
// The boot section with the Mega's fuses (BOOTSZ = 00: 4096 words): the last 8 KiB of flash.
inline constexpr uint32_t kBootSectionStart = 0x3E000;
inline constexpr uint16_t kSpl = 0x5D;            // SPL, SPH follows
inline constexpr uint16_t kReturnRegister = 24;   // r24: a bool result (avr-gcc ABI)

// Vector numbers of the encoder interrupts on the ATmega2560 (INTn is vector n + 1).
inline constexpr uint32_t kEncoderVectorNumbers[4] = {3, 4, 5, 6};  // INT2, INT3, INT4, INT5
inline constexpr int kSregI = 7;

}  // namespace atmega2560

struct AvrMachine::Irqs {
  avr_irq_t* uart_in = nullptr;
  avr_irq_t* estop = nullptr;
  avr_irq_t* limit[4] = {};   // LimitSwitch order (pins.h: PB0..PB3)
  pins::Pin limit_pin[4] = {};
  int8_t limit_level[4] = {-1, -1, -1, -1};  // the level last driven; -1: not yet
  avr_irq_t* button[3] = {};  // kButton* bit order (pins.h: PB4..PB6)
  pins::Pin button_pin[3] = {};
  avr_irq_t* encoder[2][2] = {};  // [axis][A, B]
  pins::Pin encoder_pin[2][2] = {};
  // The levels the harness drives on input pins, per port. simavr re-derives an input pin from
  // its pull-up on every write to the PORT register (the firmware writes PORTA for the motor
  // directions, where the e-stop input lives) unless the pin is marked as externally driven.
  uint8_t external_mask[16] = {};
  uint8_t external_value[16] = {};
  // What elf_read_firmware allocated (flash image, symbols); ours to free, after the core is gone.
  elf_firmware_t firmware{};
};

// Drives an input pin from outside, as a switch or an encoder does: the level sticks whatever
// the firmware writes to the port.
void drive_input(avr_t* avr, AvrMachine::Irqs& irqs, avr_irq_t* irq, const pins::Pin& pin,
                 uint32_t level);

}  // namespace autoseal::sim
