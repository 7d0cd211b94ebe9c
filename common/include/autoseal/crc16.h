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

// Feeds one byte into a running CRC (start from kCrc16Init). Bitwise, so no flash is spent on a
// table; about 100 cycles a byte on a 16 MHz AVR, ample for 115200 baud.
constexpr uint16_t crc16_update(uint16_t crc, uint8_t byte) {
  crc = static_cast<uint16_t>(crc ^ static_cast<uint16_t>(byte << 8));
  for (int bit = 0; bit < 8; ++bit) {
    crc = (crc & 0x8000u) ? static_cast<uint16_t>((crc << 1) ^ kCrc16Poly)
                          : static_cast<uint16_t>(crc << 1);
  }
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
