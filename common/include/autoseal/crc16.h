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

// The CRC of each 4-bit value: a 32-byte table, 4 bits at a time.
constexpr uint16_t kCrc16Nibble[16] = {
    0x0000, 0x1021, 0x2042, 0x3063, 0x4084, 0x50A5, 0x60C6, 0x70E7,
    0x8108, 0x9129, 0xA14A, 0xB16B, 0xC18C, 0xD1AD, 0xE1CE, 0xF1EF,
};

// Feeds one byte into a running CRC (start from kCrc16Init). Nibble-wise: about 30 cycles a byte
// on a 16 MHz AVR against ~100 bit by bit, for 32 bytes of table.
constexpr uint16_t crc16_update(uint16_t crc, uint8_t byte) {
  const uint8_t high = static_cast<uint8_t>(static_cast<uint8_t>(crc >> 12) ^ static_cast<uint8_t>(byte >> 4));
  crc = static_cast<uint16_t>(static_cast<uint16_t>(crc << 4) ^ kCrc16Nibble[high]);
  const uint8_t low = static_cast<uint8_t>(static_cast<uint8_t>(crc >> 12) ^ static_cast<uint8_t>(byte & 0x0Fu));
  crc = static_cast<uint16_t>(static_cast<uint16_t>(crc << 4) ^ kCrc16Nibble[low]);
  return crc;
}

inline uint16_t crc16(const uint8_t* data, size_t size) {
  uint16_t crc = kCrc16Init;
  for (size_t i = 0; i < size; ++i) {
    crc = crc16_update(crc, data[i]);
  }
  return crc;
}

}  // namespace autoseal

#endif  // AUTOSEAL_CRC16_H
