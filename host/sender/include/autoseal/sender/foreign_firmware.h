// What answered on a port where the autoseal controller did not: a board with another firmware
// (GRBL's banner, Marlin's start) or a bootloader (an STK500v2 or STK500v1 reply), recognised in
// the bytes that arrived while connecting. When no HELLO came, the sessions ask once more with
// bootloader_question() and end with no_controller_message(): what was found and how to flash
// autoseal, or that nothing answered.
#pragma once

#include <cstdint>
#include <span>
#include <string>

namespace autoseal::sender {

class ForeignFirmware {
 public:
  static constexpr size_t kKeptBytes = 1024;  // of the line while connecting

  void feed(std::span<const uint8_t> bytes);
  // What answered, as a phrase ("GRBL (\"Grbl 1.1h ['$' for help]\")"); empty when nothing known.
  std::string found() const;

 private:
  std::string seen_;
};

// An STK500v2 sign-on (the Mega's bootloader answers it), then STK500v1's GET_SYNC twice (an Uno's
// or Nano's optiboot answers INSYNC OK). Garbage to the autoseal controller's frame decoder.
std::span<const uint8_t> bootloader_question();

// The connect timeout's message: `found` (from ForeignFirmware::found) and how to flash autoseal,
// or that no controller answered within `timeout_s`.
std::string no_controller_message(double timeout_s, const std::string& found);

}  // namespace autoseal::sender
