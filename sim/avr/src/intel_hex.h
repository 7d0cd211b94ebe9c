// Reads an Intel HEX file (the bootloader's .hex): data records with their 16-bit offsets, the
// extended segment (02) and extended linear (04) address records, end of file (01). Every line's
// checksum is checked; a bad line is an error naming the file and the line, never a partial image.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace autoseal::sim {

struct HexRecord {
  uint32_t address = 0;  // byte address in flash
  std::vector<uint8_t> bytes;
};

// The data records of the file at `path`, in file order. Throws std::runtime_error
// ("FILE:LINE: what was expected") for a file that cannot be read or is not Intel HEX.
std::vector<HexRecord> read_intel_hex(const std::string& path);

}  // namespace autoseal::sim
