#include "autoseal/sim/firmware_machine.h"

#include <sys/stat.h>

#include <cstdio>
#include <stdexcept>

#include "autoseal/sim/avr_machine.h"

namespace autoseal::sim {

namespace {

class FirmwareMachine final : public Machine {
 public:
  FirmwareMachine(const AvrBoard& board, const PlantParams& plant, uint32_t baud)
      : board_(board), m_(board, plant, baud) {
    m_.paint_stack();
  }

  std::string description() const override {
    if (!m_.has_bootloader()) return board_.firmware_elf + " in simavr (ATmega2560, 16 MHz)";
    // What the flash holds now: avrdude may have written it since the start.
    const ImageSymbols* image = m_.image_in_flash();
    const std::string app = image != nullptr     ? image->elf
                            : m_.application_erased() ? "an erased application section"
                                                      : "an image not among --firmware/--image";
    return board_.bootloader_hex + " and " + app + " in simavr (ATmega2560, 16 MHz)";
  }
  void step() override { m_.step(); }
  void reset(ResetCause cause) override {
    m_.reset(cause);
    monitor_.reset();
  }
  bool hang_main_loop() override { return m_.hang_main_loop(); }
  void host_write(const uint8_t* data, size_t size) override { m_.host_write(data, size); }
  std::vector<uint8_t> host_read() override {
    std::vector<uint8_t> bytes = m_.host_read();
    monitor_.feed(bytes.data(), bytes.size());
    return bytes;
  }
  void set_estop(bool asserted) override { m_.set_estop(asserted); }
  std::vector<uint8_t> eeprom() const override { return m_.eeprom(); }
  void load_eeprom(const std::vector<uint8_t>& bytes) override { m_.set_eeprom(bytes); }
  void set_code_done(std::function<void(const core::CodeDone&)> fn) override {
    m_.set_code_done(std::move(fn));
  }
  ControllerView view() const override { return monitor_.view(); }
  const Plant& plant() const override { return m_.plant(); }
  int drive_x() const override { return m_.drive_x(); }
  int drive_y() const override { return m_.drive_y(); }
  uint64_t elapsed_ms() const override { return m_.elapsed_ms(); }

  std::vector<std::string> extra_stats() const override {
    const FirmwareCost c = m_.cost();
    const RamUse ram = m_.ram_use();
    char line[4][240];
    std::snprintf(line[0], sizeof line[0],
                  "firmware cycles:     control loop pass last %u, max %u (of 16000 a period); "
                  "encoder ISR max %u; missed ticks %u",
                  c.loop_cycles_last, c.loop_cycles_max, c.encoder_isr_cycles_max, c.missed_ticks);
    std::snprintf(line[1], sizeof line[1],
                  "firmware RAM:        static %u bytes, deepest stack %u bytes (since the last "
                  "reset by sealsim), never touched %u bytes",
                  ram.static_bytes, ram.stack_max_bytes, ram.free_bytes);
    std::snprintf(line[2], sizeof line[2], "MCU boots:           %u (watchdog resets included)",
                  m_.boots());
    if (!m_.has_bootloader()) return {line[0], line[1], line[2]};
    const ImageSymbols* image = m_.image_in_flash();
    std::snprintf(line[3], sizeof line[3], "image in flash:      %s%s",
                  image != nullptr ? image->elf.c_str()
                  : m_.application_erased() ? "none (erased)"
                                            : "none of --firmware/--image (its probe is not read)",
                  image != nullptr && m_.image() == nullptr ? " (not running: the bootloader is)" : "");
    return {line[0], line[1], line[2], line[3]};
  }

 private:
  AvrBoard board_;
  AvrMachine m_;
  WireMonitor monitor_;
};

}  // namespace

namespace {

void check_file(const char* option, const std::string& path) {
  struct stat st{};
  if (::stat(path.c_str(), &st) != 0) {
    throw std::runtime_error(std::string(option) + " " + path + ": no such file");
  }
  if (!S_ISREG(st.st_mode)) throw std::runtime_error(std::string(option) + " " + path + ": not a file");
}

}  // namespace

std::unique_ptr<Machine> make_firmware_machine(const AvrBoard& board, const PlantParams& plant,
                                               uint32_t baud) {
  if (!board.firmware_elf.empty()) check_file("--firmware", board.firmware_elf);
  if (!board.bootloader_hex.empty()) check_file("--bootloader", board.bootloader_hex);
  for (const std::string& image : board.known_images) check_file("--image", image);
  if (!board.known_images.empty() && board.bootloader_hex.empty()) {
    throw std::runtime_error("--image needs --bootloader: without one, the flash holds --firmware only");
  }
  return std::make_unique<FirmwareMachine>(board, plant, baud);
}

}  // namespace autoseal::sim
