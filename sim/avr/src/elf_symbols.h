// Reads one symbol's value from an ELF file's symbol table with libelf: how AvrMachine finds the
// probe, the control pass and the C runtime's addresses in sealfw.elf. Not a loader: simavr's
// elf_read_firmware loads the image.
#pragma once

#include <cstdint>
#include <string>

namespace autoseal::sim {

// The value of symbol `name` in the ELF file at `path`; *found says whether it was there (false
// too when the file cannot be read or is not an ELF file).
uint32_t elf_symbol(const std::string& path, const char* name, bool* found);

}  // namespace autoseal::sim
