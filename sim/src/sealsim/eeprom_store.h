// sealsim's EEPROM file (--eeprom): the simulated controller's EEPROM, and so its saved
// settings, kept across sealsim runs. The file is the EEPROM's 4096 bytes as they are; it is read
// once at start, and written (atomically: a reader sees the old file or the new one) when the
// EEPROM holds a newly completed settings image and at exit when anything in it changed. With
// --firmware the bytes are the simulated chip's own EEPROM.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "autoseal/sim/machine.h"

namespace autoseal::sim {

// $XDG_STATE_HOME/autoseal/sealsim.eeprom, else ~/.local/state/autoseal/sealsim.eeprom; throws
// std::runtime_error when neither variable gives an absolute directory.
std::filesystem::path default_eeprom_path();

// True when `eeprom` holds a whole settings image (magic and CRC check) at the controller's
// address: what a completed SAVE_SETTINGS leaves.
bool holds_settings_image(const std::vector<uint8_t>& eeprom);

class EepromStore {
 public:
  // `option` is --eeprom's value: "" for default_eeprom_path(), "none" for no file. An existing
  // file is loaded into `machine` (before its first step); a missing one is a blank EEPROM. A
  // file that cannot be read or is not 4096 bytes: std::runtime_error naming it and its size.
  EepromStore(const std::string& option, Machine& machine);

  // Each simulated millisecond: writes the file when the EEPROM holds a complete settings image
  // other than the file's (checked every 10 ms of simulated time).
  void poll(const Machine& machine);
  // At exit: writes the file when the EEPROM differs from it.
  void close(const Machine& machine);

  const std::filesystem::path& path() const { return path_; }
  uint32_t writes() const { return writes_; }

 private:
  void write(const std::vector<uint8_t>& bytes);

  std::filesystem::path path_;  // empty: --eeprom none
  std::vector<uint8_t> stored_;  // what the file holds (or would, blank, when it does not exist)
  uint64_t next_poll_ms_ = 0;
  uint32_t writes_ = 0;
  bool warned_ = false;
};

}  // namespace autoseal::sim
