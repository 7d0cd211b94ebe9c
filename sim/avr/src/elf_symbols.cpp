// elf_symbol(): a linear search of the ELF file's symbol tables (libelf); elf_functions(): all of
// its function symbols.
#include "elf_symbols.h"

#include <fcntl.h>
#include <gelf.h>
#include <libelf.h>
#include <unistd.h>

#include <cxxabi.h>

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <functional>

namespace autoseal::sim {

namespace {

// Calls `each` for every symbol of the file's symbol tables until it returns true.
void for_each_symbol(const std::string& path,
                     const std::function<bool(const GElf_Sym&, const char* name)>& each) {
  if (elf_version(EV_CURRENT) == EV_NONE) return;
  const int fd = ::open(path.c_str(), O_RDONLY);
  if (fd < 0) return;
  Elf* elf = elf_begin(fd, ELF_C_READ, nullptr);
  Elf_Scn* section = nullptr;
  bool done = false;
  while (elf != nullptr && !done && (section = elf_nextscn(elf, section)) != nullptr) {
    GElf_Shdr header;
    if (gelf_getshdr(section, &header) == nullptr || header.sh_type != SHT_SYMTAB) continue;
    Elf_Data* symbols = elf_getdata(section, nullptr);
    const size_t count = header.sh_entsize ? header.sh_size / header.sh_entsize : 0;
    for (size_t i = 0; symbols != nullptr && i < count && !done; ++i) {
      GElf_Sym symbol;
      if (gelf_getsym(symbols, static_cast<int>(i), &symbol) == nullptr) continue;
      const char* symbol_name = elf_strptr(elf, header.sh_link, symbol.st_name);
      if (symbol_name != nullptr) done = each(symbol, symbol_name);
    }
  }
  if (elf != nullptr) elf_end(elf);
  ::close(fd);
}

std::string demangled(const char* name) {
  int status = 0;
  char* d = abi::__cxa_demangle(name, nullptr, nullptr, &status);
  std::string out = status == 0 && d != nullptr ? d : name;
  std::free(d);
  return out;
}

}  // namespace

uint32_t elf_symbol(const std::string& path, const char* name, bool* found) {
  *found = false;
  uint32_t value = 0;
  for_each_symbol(path, [&](const GElf_Sym& symbol, const char* symbol_name) {
    if (std::strcmp(symbol_name, name) != 0) return false;
    value = static_cast<uint32_t>(symbol.st_value);
    *found = true;
    return true;
  });
  return value;
}

std::vector<ElfFunction> elf_functions(const std::string& path) {
  std::vector<ElfFunction> functions;
  for_each_symbol(path, [&](const GElf_Sym& symbol, const char* name) {
    // libgcc's assembly routines (__mulsi3, __udivmodsi4, the prologue saves) are untyped.
    const int type = GELF_ST_TYPE(symbol.st_info);
    if ((type == STT_FUNC || type == STT_NOTYPE) && symbol.st_size > 0) {
      functions.push_back({static_cast<uint32_t>(symbol.st_value),
                           static_cast<uint32_t>(symbol.st_size), demangled(name)});
    }
    return false;
  });
  std::sort(functions.begin(), functions.end(),
            [](const ElfFunction& a, const ElfFunction& b) { return a.address < b.address; });
  return functions;
}

}  // namespace autoseal::sim
