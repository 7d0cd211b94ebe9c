#include "intel_hex.h"

#include <fstream>
#include <stdexcept>

namespace autoseal::sim {

namespace {

int hex_digit(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  return -1;
}

}  // namespace

std::vector<HexRecord> read_intel_hex(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot be read");
  std::vector<HexRecord> records;
  uint32_t base = 0;
  bool ended = false;
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    const std::string where = path + ":" + std::to_string(number) + ": ";
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    if (ended) throw std::runtime_error(where + "a record after the end-of-file record");
    if (line[0] != ':' || line.size() < 11 || line.size() % 2 == 0) {
      throw std::runtime_error(where + "expected an Intel HEX record (':' and an even count of hex digits)");
    }
    std::vector<uint8_t> b;
    for (size_t i = 1; i + 1 < line.size(); i += 2) {
      const int hi = hex_digit(line[i]), lo = hex_digit(line[i + 1]);
      if (hi < 0 || lo < 0) throw std::runtime_error(where + "a character that is not a hex digit");
      b.push_back(static_cast<uint8_t>(hi * 16 + lo));
    }
    if (b.size() != 5u + b[0]) {
      throw std::runtime_error(where + "the record's length byte says " + std::to_string(b[0]) +
                               " data bytes, the line has " + std::to_string(b.size() - 5));
    }
    uint8_t sum = 0;
    for (uint8_t v : b) sum = static_cast<uint8_t>(sum + v);
    if (sum != 0) throw std::runtime_error(where + "bad checksum");
    const uint32_t offset = (static_cast<uint32_t>(b[1]) << 8) | b[2];
    const uint32_t value = b[0] >= 2 ? (static_cast<uint32_t>(b[4]) << 8) | b[5] : 0;
    switch (b[3]) {
      case 0x00:
        records.push_back({base + offset, std::vector<uint8_t>(b.begin() + 4, b.end() - 1)});
        break;
      case 0x01: ended = true; break;
      case 0x02:
        if (b[0] != 2) throw std::runtime_error(where + "an extended segment address of 2 bytes expected");
        base = value << 4;
        break;
      case 0x04:
        if (b[0] != 2) throw std::runtime_error(where + "an extended linear address of 2 bytes expected");
        base = value << 16;
        break;
      case 0x03:
      case 0x05:
        break;  // start addresses: the AVR starts at its reset vector, whatever they say
      default:
        throw std::runtime_error(where + "unknown record type " + std::to_string(b[3]));
    }
  }
  if (!ended) throw std::runtime_error(path + ": no end-of-file record (a truncated file?)");
  return records;
}

}  // namespace autoseal::sim
