// CRC-16/IBM-3740 (poly 0x1021, init 0xFFFF, not reflected, xorout 0x0000; check "123456789" =
// 0x29B1), the checksum of every protocol frame. Often mis-called "CCITT"; named here by parameters.
#ifndef AUTOSEAL_CRC16_H
#define AUTOSEAL_CRC16_H

#include <stddef.h>
#include <stdint.h>

namespace autoseal {

constexpr uint16_t kCrc16Init = 0xFFFF;
constexpr uint16_t kCrc16Poly = 0x1021;
constexpr uint16_t kCrc16Check = 0x29B1;

// Feeds one byte into a running CRC (start from kCrc16Init). Byte-wise without a table: the
// polynomial's three terms (x^12, x^5, 1) as shifts of the byte's two folded nibbles, about 50
// cycles a byte on a 16 MHz AVR against ~90 for a nibble table and more bit by bit.
constexpr uint16_t crc16_update(uint16_t crc, uint8_t byte) {
  uint8_t x = static_cast<uint8_t>(static_cast<uint8_t>(crc >> 8) ^ byte);
  x = static_cast<uint8_t>(x ^ (x >> 4));
  const uint16_t w = x;  // unsigned before the shifts: int is 16 bits on the AVR
  return static_cast<uint16_t>(static_cast<uint16_t>(crc << 8) ^ static_cast<uint16_t>(w << 12) ^
                               static_cast<uint16_t>(w << 5) ^ w);
}

// The check value, at compile time: crc16_update is the polynomial kCrc16Poly names.
constexpr uint16_t crc16_of(const char* text, size_t size, uint16_t crc = kCrc16Init) {
  return size == 0 ? crc
                   : crc16_of(text + 1, size - 1, crc16_update(crc, static_cast<uint8_t>(*text)));
}
static_assert(crc16_of("123456789", 9) == kCrc16Check, "crc16_update is not CRC-16/IBM-3740");
static_assert(kCrc16Poly == 0x1021, "crc16_update's shifts (12, 5, 0) are this polynomial's terms");

inline uint16_t crc16(const uint8_t* data, size_t size) {
  uint16_t crc = kCrc16Init;
  for (size_t i = 0; i < size; ++i) {
    crc = crc16_update(crc, data[i]);
  }
  return crc;
}

}  // namespace autoseal

#endif  // AUTOSEAL_CRC16_H
