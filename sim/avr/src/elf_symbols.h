// Reads one symbol's value from an ELF file's symbol table with libelf: how AvrMachine finds the
// probe, the control pass and the C runtime's addresses in sealfw.elf. Not a loader: simavr's
// elf_read_firmware loads the image.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace autoseal::sim {

// The value of symbol `name` in the ELF file at `path`; *found says whether it was there (false
// too when the file cannot be read or is not an ELF file).
uint32_t elf_symbol(const std::string& path, const char* name, bool* found);

// A function of the image: its byte address in flash, its size in bytes, its demangled name.
struct ElfFunction {
  uint32_t address = 0;
  uint32_t size = 0;
  std::string name;
};
// Every function symbol (STT_FUNC, or untyped as libgcc's assembly routines; size > 0) of the ELF file at `path`, by address; empty when the
// file cannot be read.
std::vector<ElfFunction> elf_functions(const std::string& path);

}  // namespace autoseal::sim
