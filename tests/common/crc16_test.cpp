#include "autoseal/crc16.h"

#include <gtest/gtest.h>

#include <cstring>

namespace autoseal {
namespace {

TEST(Crc16, Ibm3740CheckValue) {
  const char* check = "123456789";
  EXPECT_EQ(crc16(reinterpret_cast<const uint8_t*>(check), std::strlen(check)), 0x29B1);
  EXPECT_EQ(kCrc16Check, 0x29B1);
}

TEST(Crc16, IsNotTheOtherSixteenBitCrcs) {
  const char* check = "123456789";
  const uint16_t crc = crc16(reinterpret_cast<const uint8_t*>(check), std::strlen(check));
  EXPECT_NE(crc, 0x2189);  // CRC-16/KERMIT
  EXPECT_NE(crc, 0x31C3);  // CRC-16/XMODEM
}

TEST(Crc16, EmptyInputIsTheInitValue) { EXPECT_EQ(crc16(nullptr, 0), 0xFFFF); }

TEST(Crc16, DetectsEverySingleBitFlip) {
  uint8_t data[32];
  for (size_t i = 0; i < sizeof data; ++i) data[i] = static_cast<uint8_t>(i * 37 + 11);
  const uint16_t good = crc16(data, sizeof data);
  for (size_t byte = 0; byte < sizeof data; ++byte) {
    for (int bit = 0; bit < 8; ++bit) {
      data[byte] = static_cast<uint8_t>(data[byte] ^ (1u << bit));
      EXPECT_NE(crc16(data, sizeof data), good);
      data[byte] = static_cast<uint8_t>(data[byte] ^ (1u << bit));
    }
  }
}

}  // namespace
}  // namespace autoseal
