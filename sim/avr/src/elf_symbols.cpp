// elf_symbol(): a linear search of the ELF file's symbol tables (libelf).
#include "elf_symbols.h"

#include <fcntl.h>
#include <gelf.h>
#include <libelf.h>
#include <unistd.h>

#include <cstring>

namespace autoseal::sim {

uint32_t elf_symbol(const std::string& path, const char* name, bool* found) {
  *found = false;
  if (elf_version(EV_CURRENT) == EV_NONE) return 0;
  const int fd = ::open(path.c_str(), O_RDONLY);
  if (fd < 0) return 0;
  uint32_t value = 0;
  Elf* elf = elf_begin(fd, ELF_C_READ, nullptr);
  Elf_Scn* section = nullptr;
  while (elf != nullptr && !*found && (section = elf_nextscn(elf, section)) != nullptr) {
    GElf_Shdr header;
    if (gelf_getshdr(section, &header) == nullptr || header.sh_type != SHT_SYMTAB) continue;
    Elf_Data* symbols = elf_getdata(section, nullptr);
    const size_t count = header.sh_entsize ? header.sh_size / header.sh_entsize : 0;
    for (size_t i = 0; symbols != nullptr && i < count; ++i) {
      GElf_Sym symbol;
      if (gelf_getsym(symbols, static_cast<int>(i), &symbol) == nullptr) continue;
      const char* symbol_name = elf_strptr(elf, header.sh_link, symbol.st_name);
      if (symbol_name != nullptr && std::strcmp(symbol_name, name) == 0) {
        value = static_cast<uint32_t>(symbol.st_value);
        *found = true;
        break;
      }
    }
  }
  if (elf != nullptr) elf_end(elf);
  ::close(fd);
  return value;
}

}  // namespace autoseal::sim
