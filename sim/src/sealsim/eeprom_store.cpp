#include "eeprom_store.h"

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <string_view>
#include <system_error>

#include "autoseal/atomic_write.h"
#include "autoseal/core/controller.h"
#include "autoseal/crc16.h"
#include "autoseal/sim/sim_machine.h"

namespace autoseal::sim {

namespace {

constexpr size_t kEepromSize = SimMachine::kEepromSize;
constexpr uint64_t kPollIntervalMs = 10;

std::filesystem::path absolute_env(const char* name) {
  const char* value = std::getenv(name);
  if (value == nullptr || *value == '\0') return {};
  std::filesystem::path path(value);
  return path.is_absolute() ? path : std::filesystem::path{};
}

}  // namespace

std::filesystem::path default_eeprom_path() {
  if (std::filesystem::path state = absolute_env("XDG_STATE_HOME"); !state.empty()) {
    return state / "autoseal" / "sealsim.eeprom";
  }
  if (std::filesystem::path home = absolute_env("HOME"); !home.empty()) {
    return home / ".local" / "state" / "autoseal" / "sealsim.eeprom";
  }
  throw std::runtime_error(
      "--eeprom: neither $XDG_STATE_HOME nor $HOME is an absolute directory for the default "
      "file; give --eeprom FILE or --eeprom none");
}

bool holds_settings_image(const std::vector<uint8_t>& eeprom) {
  using core::Controller;
  const size_t at = Controller::kSettingsEepromAddress;
  const size_t size = Controller::kSettingsImageSize;
  if (eeprom.size() < at + size) return false;
  const uint8_t* image = eeprom.data() + at;
  if (image[0] != Controller::kSettingsMagic0 || image[1] != Controller::kSettingsMagic1) {
    return false;
  }
  const uint16_t stored = static_cast<uint16_t>(image[size - 2] | image[size - 1] << 8);
  return crc16(image, size - 2) == stored;
}

EepromStore::EepromStore(const std::string& option, Machine& machine)
    : stored_(kEepromSize, 0xFF) {
  if (option == "none") return;
  path_ = option.empty() ? default_eeprom_path() : std::filesystem::path(option);
  std::error_code ec;
  if (!std::filesystem::exists(path_, ec)) return;  // the first run: a blank EEPROM
  std::ifstream in(path_, std::ios::binary);
  if (!in) throw std::runtime_error("--eeprom: cannot read " + path_.string());
  std::vector<uint8_t> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (bytes.size() != kEepromSize) {
    throw std::runtime_error("--eeprom: " + path_.string() + " has " + std::to_string(bytes.size()) +
                             " bytes, expected " + std::to_string(kEepromSize) +
                             " (the ATmega2560's EEPROM as it is); remove it or give another file");
  }
  machine.load_eeprom(bytes);
  stored_ = std::move(bytes);
}

void EepromStore::poll(const Machine& machine) {
  if (path_.empty() || machine.elapsed_ms() < next_poll_ms_) return;
  next_poll_ms_ = machine.elapsed_ms() + kPollIntervalMs;
  std::vector<uint8_t> now = machine.eeprom();
  if (now != stored_ && holds_settings_image(now)) write(now);
}

void EepromStore::close(const Machine& machine) {
  if (path_.empty()) return;
  std::vector<uint8_t> now = machine.eeprom();
  if (now.size() == kEepromSize && now != stored_) write(now);
}

void EepromStore::write(const std::vector<uint8_t>& bytes) {
  try {
    // A bare file name lives in the current directory: nothing to create.
    if (!path_.parent_path().empty()) std::filesystem::create_directories(path_.parent_path());
    write_file_atomically(path_, std::string_view(reinterpret_cast<const char*>(bytes.data()),
                                                  bytes.size()));
    stored_ = bytes;
    ++writes_;
  } catch (const std::exception& e) {
    // The simulation goes on; the settings of this run are not kept. Said once.
    if (!warned_) std::fprintf(stderr, "sealsim: warning: --eeprom: %s\n", e.what());
    warned_ = true;
  }
}

}  // namespace autoseal::sim
