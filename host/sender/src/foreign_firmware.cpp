// Recognising another firmware or a bootloader on the port (foreign_firmware.h).
#include "autoseal/sender/foreign_firmware.h"

#include <algorithm>

#include "autoseal/sender/text_format.h"

namespace autoseal::sender {

namespace {

// The line of `text` that holds `pos`, printable characters only, at most 60 of them.
std::string line_at(const std::string& text, size_t pos) {
  const size_t begin = text.find_last_of("\r\n", pos);
  const size_t start = begin == std::string::npos ? 0 : begin + 1;
  const size_t end = text.find_first_of("\r\n", pos);
  std::string line;
  for (size_t i = start; i < std::min(end, text.size()) && line.size() < 60; ++i) {
    const unsigned char c = static_cast<unsigned char>(text[i]);
    if (c >= 0x20 && c < 0x7F) line.push_back(static_cast<char>(c));
  }
  return line;
}

// An STK500v2 message (AVR068): 1B seq size(2, big-endian) 0E body checksum (XOR of all before).
// Returns its body's first byte (the answer's command id) in *command.
bool has_stk500v2_message(const std::string& s, uint8_t* command) {
  for (size_t i = 0; i + 6 <= s.size(); ++i) {
    if (static_cast<uint8_t>(s[i]) != 0x1B || static_cast<uint8_t>(s[i + 4]) != 0x0E) continue;
    const size_t size = (static_cast<size_t>(static_cast<uint8_t>(s[i + 2])) << 8) |
                        static_cast<uint8_t>(s[i + 3]);
    if (size == 0 || size > 275 || i + 5 + size + 1 > s.size()) continue;
    uint8_t x = 0;
    for (size_t k = i; k < i + 5 + size; ++k) x = static_cast<uint8_t>(x ^ static_cast<uint8_t>(s[k]));
    if (x != static_cast<uint8_t>(s[i + 5 + size])) continue;
    *command = static_cast<uint8_t>(s[i + 5]);
    return true;
  }
  return false;
}

}  // namespace

void ForeignFirmware::feed(std::span<const uint8_t> bytes) {
  const size_t room = kKeptBytes - std::min(kKeptBytes, seen_.size());
  seen_.append(reinterpret_cast<const char*>(bytes.data()), std::min(room, bytes.size()));
}

std::string ForeignFirmware::found() const {
  uint8_t command = 0;
  if (has_stk500v2_message(seen_, &command)) {
    return command == 0x01 ? "an STK500v2 bootloader (it answered a sign-on: the Arduino Mega 2560's own)"
                           : "an STK500v2 bootloader (the Arduino Mega 2560's own)";
  }
  if (size_t p = seen_.find("Grbl "); p != std::string::npos) {
    return "GRBL (\"" + line_at(seen_, p) + "\")";
  }
  if (size_t p = seen_.find("Marlin"); p != std::string::npos) {
    return "Marlin (\"" + line_at(seen_, p) + "\")";
  }
  for (size_t p = seen_.find("start"); p != std::string::npos; p = seen_.find("start", p + 1)) {
    if (line_at(seen_, p) == "start") return "Marlin (its \"start\" line)";
  }
  if (seen_.find("\x14\x10") != std::string::npos) {
    return "an STK500v1 bootloader (optiboot, as on an Arduino Uno or Nano: not a Mega 2560's)";
  }
  return "";
}

std::span<const uint8_t> bootloader_question() {
  static constexpr uint8_t kQuestion[] = {
      0x1B, 0x01, 0x00, 0x01, 0x0E, 0x01, 0x14,  // STK500v2 CMD_SIGN_ON, seq 1, its checksum
      0x30, 0x20, 0x30, 0x20,                    // STK500v1 GET_SYNC, CRC_EOP, twice
  };
  return kQuestion;
}

std::string no_controller_message(double timeout_s, const std::string& found) {
  if (found.empty()) {
    return format("no controller answered: no HELLO within %.1f s of opening the port, CONNECT "
                  "included. Is the controller powered and flashed, is this its port, is the baud "
                  "rate right (--baud)?",
                  timeout_s);
  }
  return "not the autoseal controller: " + found +
         " answered on this port, and no HELLO came. Flash the autoseal firmware: cmake --preset "
         "firmware -DAVRDUDE_PORT=<this port> && cmake --build --preset firmware --target flash "
         "(README, Firmware)";
}

}  // namespace autoseal::sender
