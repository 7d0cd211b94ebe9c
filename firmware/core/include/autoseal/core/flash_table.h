// Constant tables in program memory: on the AVR a `const` table is copied into RAM at start-up
// (its data space is the RAM) unless it is put in flash and read with LPM. The one place the
// portable core knows the AVR: AUTOSEAL_FLASH marks such a table, flash_copy reads an entry.
// On the host both are plain memory.
#ifndef AUTOSEAL_CORE_FLASH_TABLE_H
#define AUTOSEAL_CORE_FLASH_TABLE_H

#include <stddef.h>

#ifdef __AVR__
#include <avr/pgmspace.h>
#define AUTOSEAL_FLASH PROGMEM
#else
#define AUTOSEAL_FLASH
#endif

namespace autoseal {
namespace core {

// Copies `size` bytes of an AUTOSEAL_FLASH table entry at `from` into RAM at `to`.
inline void flash_copy(void* to, const void* from, size_t size) {
#ifdef __AVR__
  memcpy_P(to, from, size);
#else
  unsigned char* d = static_cast<unsigned char*>(to);
  const unsigned char* s = static_cast<const unsigned char*>(from);
  for (size_t i = 0; i < size; ++i) d[i] = s[i];
#endif
}

}  // namespace core
}  // namespace autoseal

#endif  // AUTOSEAL_CORE_FLASH_TABLE_H
