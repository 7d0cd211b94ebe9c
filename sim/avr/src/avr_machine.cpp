// AvrMachine itself: loading sealfw.elf into simavr's ATmega2560, wiring the UART and the pins,
// reset and the hung loop, the byte queues to the host at the emulated baud rate, and the time
// loop that advances CPU, plant and encoders together. What the pins mean for the plant is in
// plant_wiring.cpp, the probe's records in probe_reader.cpp, the cycle and RAM figures in
// firmware_cost.cpp; the ELF symbol lookup in elf_symbols.cpp.
#include "autoseal/sim/avr_machine.h"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <stdexcept>
#include <string>

#include "atmega2560.h"
#include "elf_symbols.h"
#include "intel_hex.h"
#include "probe.h"

namespace autoseal::sim {

namespace {

using atmega2560::kCpuHz;
using atmega2560::kEncoderVectorNumbers;
constexpr uint64_t kCyclesPerMs = kCpuHz / 1000;
constexpr uint64_t kSubstepCycles = 400;      // 25 us: plant, PWM and encoders update this often

// simavr polls an INTn pin held low every cycle for as long as it stays low when its interrupt was
// in the reset's low-level mode as it went low ("strict" level triggering), even after the
// program has set the pin to any-edge: with two encoder pins resting low, 3000 host instructions
// per AVR cycle. Neither image uses a level-triggered INTn (sealfw: any edge on INT0, INT2..INT5;
// the bootloader: no interrupts), so the polling goes; simavr's reset turns it on again.
void no_level_polling(avr_t* avr) {
  for (uint8_t i = 0; i < 8; ++i) avr_extint_set_strict_lvl_trig(avr, i, 0);
}

}  // namespace

namespace {

// simavr's ELF loader, with its progress messages kept off stdout (where sealsim's first line
// must be the pty path). False when simavr cannot load the file.
bool read_elf(const std::string& path, elf_firmware_t* firmware) {
  std::fflush(stdout);
  const int saved_stdout = ::dup(STDOUT_FILENO);
  const int null_fd = ::open("/dev/null", O_WRONLY);
  if (saved_stdout >= 0 && null_fd >= 0) ::dup2(null_fd, STDOUT_FILENO);
  const int loaded = elf_read_firmware(path.c_str(), firmware);
  std::fflush(stdout);
  if (saved_stdout >= 0) {
    ::dup2(saved_stdout, STDOUT_FILENO);
    ::close(saved_stdout);
  }
  if (null_fd >= 0) ::close(null_fd);
  return loaded == 0;
}

void free_elf(elf_firmware_t* firmware) {
  std::free(firmware->flash);
  std::free(firmware->eeprom);
  std::free(firmware->fuse);
  std::free(firmware->lockbits);
  for (uint32_t i = 0; i < firmware->symbolcount; ++i) std::free(firmware->symbol[i]);
  std::free(firmware->symbol);
  *firmware = elf_firmware_t{};
}

}  // namespace

namespace {

// read_image_symbols(), and with `loaded` the ELF as simavr read it, for avr_load_firmware (the
// caller frees it); without, it is freed here.
ImageSymbols image_symbols(const std::string& elf_path, elf_firmware_t* loaded) {
  ImageSymbols image;
  image.elf = elf_path;
  bool found = false;
  const uint32_t probe = elf_symbol(elf_path, pins::kProbeSymbol, &found);
  if (!found) {
    throw std::runtime_error(elf_path + ": not a sealfw image (no " + pins::kProbeSymbol +
                             " symbol, or not a readable ELF file)");
  }
  image.probe = static_cast<uint16_t>(probe & 0xFFFF);  // data space is 0x800000 + address
  image.stop_program = elf_symbol(elf_path, "__stop_program", &found);
  if (!found) throw std::runtime_error(elf_path + ": no __stop_program symbol");
  image.control_pass = elf_symbol(elf_path, pins::kControlPassSymbol, &found);
  if (!found) throw std::runtime_error(elf_path + ": no " + pins::kControlPassSymbol + " symbol");
  image.heap_start = static_cast<uint16_t>(elf_symbol(elf_path, "__heap_start", &found) & 0xFFFF);
  if (!found) image.heap_start = 0;
  elf_firmware_t firmware{};
  if (!read_elf(elf_path, &firmware)) {
    free_elf(&firmware);
    throw std::runtime_error(elf_path + ": simavr cannot load it");
  }
  if (firmware.flashbase != 0) {
    free_elf(&firmware);
    throw std::runtime_error(elf_path + ": its program does not start at address 0");
  }
  image.program.assign(firmware.flash, firmware.flash + firmware.flashsize);
  if (loaded != nullptr) {
    *loaded = firmware;
  } else {
    free_elf(&firmware);
  }
  return image;
}

}  // namespace

ImageSymbols read_image_symbols(const std::string& elf_path) { return image_symbols(elf_path, nullptr); }

AvrMachine::AvrMachine(const std::string& elf_path, const PlantParams& plant, uint32_t baud)
    : AvrMachine(AvrBoard{elf_path, "", {}}, plant, baud) {}

AvrMachine::AvrMachine(const AvrBoard& board, const PlantParams& plant, uint32_t baud)
    : irqs_(std::make_unique<Irqs>()),
      plant_(plant),
      baud_(baud),
      cycles_per_byte_(baud == 0 ? 1 : static_cast<uint64_t>(kCpuHz) * 10 / baud) {
  if (board.firmware_elf.empty() && board.bootloader_hex.empty()) {
    throw std::invalid_argument("a board with neither an image nor a bootloader");
  }
  for (const std::string& elf : board.known_images) {
    if (elf != board.firmware_elf) images_.push_back(read_image_symbols(elf));
  }
  // The power-up image last, first in images_: read once, for its symbols and for simavr.
  elf_firmware_t& firmware = irqs_->firmware;  // freed by the destructor
  if (!board.firmware_elf.empty()) {
    images_.insert(images_.begin(), image_symbols(board.firmware_elf, &firmware));
  }
  avr_ = avr_make_mcu_by_name("atmega2560");
  if (avr_ == nullptr) throw std::runtime_error("simavr has no atmega2560 core");
  avr_init(avr_);
  no_level_polling(avr_);
  avr_->frequency = kCpuHz;
  avr_->log = 0;  // simavr's own console messages would end up in sealsim's stdout
  if (!board.firmware_elf.empty()) avr_load_firmware(avr_, &firmware);
  if (!board.bootloader_hex.empty()) load_bootloader(board.bootloader_hex);
  select_image(board.firmware_elf.empty() || bootloader_ ? nullptr : &images_.front());
  for (int i = 0; i < 4; ++i) encoder_vectors_[i] = kEncoderVectorNumbers[i] * avr_->vector_size * 2;

  uint32_t flags = 0;
  avr_ioctl(avr_, AVR_IOCTL_UART_GET_FLAGS('0'), &flags);
  // No console lines from the UART; and no poll sleep: simavr would otherwise sleep in wall time
  // on every read of the status register with nothing received, which a polling program (the
  // bootloader) does in a tight loop: simulated time would crawl and avrdude time out.
  flags &= ~static_cast<uint32_t>(AVR_UART_FLAG_STDIO | AVR_UART_FLAG_POLL_SLEEP);
  avr_ioctl(avr_, AVR_IOCTL_UART_SET_FLAGS('0'), &flags);
  irqs_->uart_in = avr_io_getirq(avr_, AVR_IOCTL_UART_GETIRQ('0'), UART_IRQ_INPUT);
  avr_irq_register_notify(avr_io_getirq(avr_, AVR_IOCTL_UART_GETIRQ('0'), UART_IRQ_OUTPUT),
                          &AvrMachine::on_uart_out, this);
  avr_irq_register_notify(avr_io_getirq(avr_, AVR_IOCTL_UART_GETIRQ('0'), UART_IRQ_OUT_XON),
                          &AvrMachine::on_uart_xon, this);
  avr_irq_register_notify(avr_io_getirq(avr_, AVR_IOCTL_UART_GETIRQ('0'), UART_IRQ_OUT_XOFF),
                          &AvrMachine::on_uart_xoff, this);

  auto pin_irq = [this](const pins::Pin& pin) {
    const char port = pin.port;
    return avr_io_getirq(avr_, static_cast<uint32_t>(AVR_IOCTL_IOPORT_GETIRQ(port)), pin.bit);
  };
  irqs_->estop = pin_irq(pins::kEmergencyStop);
  irqs_->encoder[0][0] = pin_irq(pins::kEncoderXA);
  irqs_->encoder[0][1] = pin_irq(pins::kEncoderXB);
  irqs_->encoder[1][0] = pin_irq(pins::kEncoderYA);
  irqs_->encoder[1][1] = pin_irq(pins::kEncoderYB);
  irqs_->encoder_pin[0][0] = pins::kEncoderXA;
  irqs_->encoder_pin[0][1] = pins::kEncoderXB;
  irqs_->encoder_pin[1][0] = pins::kEncoderYA;
  irqs_->encoder_pin[1][1] = pins::kEncoderYB;
  const pins::Pin limits[kLimitSwitchCount] = {pins::kLimitXMin, pins::kLimitXMax,
                                               pins::kLimitYMin, pins::kLimitYMax};
  for (int i = 0; i < kLimitSwitchCount; ++i) {
    irqs_->limit_pin[i] = limits[i];
    irqs_->limit[i] = pin_irq(limits[i]);
  }
  const pins::Pin buttons[3] = {pins::kButtonCycleStartPin, pins::kButtonFeedHoldPin,
                                pins::kButtonAbortPin};
  for (int i = 0; i < 3; ++i) {
    irqs_->button_pin[i] = buttons[i];
    irqs_->button[i] = pin_irq(buttons[i]);
  }
  set_estop(false);
  set_buttons(0);
  drive_switches();
  for (int axis = 0; axis < 2; ++axis) {
    emitted_count_[axis] = plant_.encoder_count(static_cast<Axis>(axis));
    const uint8_t state = pins::kQuadratureSequence[emitted_count_[axis] & 3];
    drive_input(avr_, *irqs_, irqs_->encoder[axis][0], irqs_->encoder_pin[axis][0], (state >> 1) & 1u);
    drive_input(avr_, *irqs_, irqs_->encoder[axis][1], irqs_->encoder_pin[axis][1], state & 1u);
  }
  boots_ = 1;
}

AvrMachine::~AvrMachine() {
  if (avr_ != nullptr) avr_terminate(avr_);
  free_elf(&irqs_->firmware);
}

void AvrMachine::load_bootloader(const std::string& hex_path) {
  const std::vector<HexRecord> records = read_intel_hex(hex_path);
  if (records.empty()) throw std::runtime_error(hex_path + ": no data records");
  const uint32_t flash_bytes = avr_->flashend + 1;
  for (const HexRecord& r : records) {
    if (r.address < atmega2560::kBootSectionStart || r.address + r.bytes.size() > flash_bytes) {
      char range[80];
      std::snprintf(range, sizeof range, "0x%05X..0x%05X", static_cast<unsigned>(r.address),
                    static_cast<unsigned>(r.address + r.bytes.size()));
      throw std::runtime_error(hex_path + ": data at " + range +
                               ", outside the boot section (0x3E000..0x40000): not a Mega 2560 "
                               "bootloader");
    }
    std::memcpy(avr_->flash + r.address, r.bytes.data(), r.bytes.size());
  }
  // BOOTRST programmed: every reset starts the bootloader, which starts the application at 0.
  avr_->reset_pc = atmega2560::kBootSectionStart;
  avr_->pc = avr_->reset_pc;
  avr_->codeend = avr_->flashend;
  bootloader_ = true;
}

uint32_t AvrMachine::application_end() const {
  return bootloader_ ? atmega2560::kBootSectionStart : avr_->flashend + 1;
}

std::vector<uint8_t> AvrMachine::application_flash() const {
  return std::vector<uint8_t>(avr_->flash, avr_->flash + application_end());
}

void AvrMachine::select_image(const ImageSymbols* image) {
  running_ = image;
  probe_address_ = image ? image->probe : 0;
  stop_program_address_ = image ? image->stop_program : 0;
  control_pass_address_ = image ? image->control_pass : 0;
  heap_start_ = image ? image->heap_start : 0;
}

const ImageSymbols* AvrMachine::image_in_flash() const {
  for (const ImageSymbols& image : images_) {
    if (image.program.size() <= atmega2560::kBootSectionStart &&
        std::memcmp(avr_->flash, image.program.data(), image.program.size()) == 0) {
      return &image;
    }
  }
  return nullptr;
}

bool AvrMachine::application_erased() const {
  return std::all_of(avr_->flash, avr_->flash + application_end(), [](uint8_t b) { return b == 0xFF; });
}

void AvrMachine::start_run() {
  // RAM survives a reset, the probe's magic too until the C runtime clears .bss a few thousand
  // cycles later: clear it now (as the runtime will) so old records are never read as new ones.
  if (running_ != nullptr) {
    avr_->data[probe_address_ + pins::kProbeMagic] = 0;
    avr_->data[probe_address_ + pins::kProbeMagic + 1] = 0;
  }
  probe_live_ = false;
  probe_seen_ = 0;
  in_control_pass_ = false;
  last_pass_cycle_ = 0;
  pass_return_cycle_ = 0;
  in_encoder_isr_ = false;
}

void AvrMachine::on_application_start() {
  // The bootloader jumped to 0: which image is it? Known by its program bytes in flash.
  select_image(image_in_flash());
  start_run();
}

uint64_t AvrMachine::cycles() const { return avr_->cycle; }

uint8_t AvrMachine::data(uint16_t address) const { return avr_->data[address]; }

void AvrMachine::on_uart_out(avr_irq_t*, uint32_t value, void* self) {
  auto* m = static_cast<AvrMachine*>(self);
  m->to_host_.push_back(static_cast<uint8_t>(value));
  m->last_uart_out_cycle_ = m->avr_->cycle;
}
void AvrMachine::on_uart_xon(avr_irq_t*, uint32_t, void* self) {
  static_cast<AvrMachine*>(self)->uart_xoff_ = false;
}
void AvrMachine::on_uart_xoff(avr_irq_t*, uint32_t, void* self) {
  static_cast<AvrMachine*>(self)->uart_xoff_ = true;
}

void AvrMachine::after_reset() {
  start_run();
  // With a bootloader, the application is not known until it starts.
  if (bootloader_) select_image(nullptr);
  no_level_polling(avr_);
  // The reset returned the ports to their power-on state: drive the switch and encoder pins
  // again at the levels they really have.
  std::memset(irqs_->external_mask, 0, sizeof irqs_->external_mask);
  const auto redrive = [this](avr_irq_t* irq, const pins::Pin& pin, uint32_t level) {
    avr_raise_irq(irq, level ? 0 : 1);
    drive_input(avr_, *irqs_, irq, pin, level);
  };
  redrive(irqs_->estop, pins::kEmergencyStop, estop_asserted_ ? 0 : 1);
  for (int i = 0; i < kLimitSwitchCount; ++i) {
    const uint32_t level = plant_.limit_input(static_cast<LimitSwitch>(i)) ? 1 : 0;
    irqs_->limit_level[i] = static_cast<int8_t>(level);
    redrive(irqs_->limit[i], irqs_->limit_pin[i], level);
  }
  for (int i = 0; i < 3; ++i) {
    redrive(irqs_->button[i], irqs_->button_pin[i], ((static_cast<unsigned>(buttons_) >> i) & 1u) ? 0u : 1u);
  }
  for (int axis = 0; axis < 2; ++axis) {
    const uint8_t state = pins::kQuadratureSequence[emitted_count_[axis] & 3];
    redrive(irqs_->encoder[axis][0], irqs_->encoder_pin[axis][0], (state >> 1) & 1u);
    redrive(irqs_->encoder[axis][1], irqs_->encoder_pin[axis][1], state & 1u);
  }
}

void AvrMachine::reset(ResetCause cause) {
  stack_painted_ = false;
  avr_reset(avr_);
  if (cause == ResetCause::kExternal) {
    // The reset pin (DTR): MCUSR says EXTRF, as the part's own reset logic sets it.
    avr_regbit_clear(avr_, avr_->reset_flags.porf);
    avr_regbit_clear(avr_, avr_->reset_flags.borf);
    avr_regbit_clear(avr_, avr_->reset_flags.wdrf);
    avr_regbit_set(avr_, avr_->reset_flags.extrf);
  }
  after_reset();
  ++boots_;
  to_controller_.clear();
  uart_xoff_ = false;
  read_outputs();
}

std::vector<uint8_t> AvrMachine::eeprom() const {
  avr_eeprom_desc_t desc{};
  desc.ee = nullptr;  // simavr then points it at its own bytes
  desc.offset = 0;
  desc.size = 0;
  avr_ioctl(avr_, AVR_IOCTL_EEPROM_GET, &desc);
  if (desc.ee == nullptr) return {};
  return std::vector<uint8_t>(desc.ee, desc.ee + atmega2560::kEepromSize);
}

void AvrMachine::set_eeprom(const std::vector<uint8_t>& bytes) {
  if (bytes.size() != atmega2560::kEepromSize) {
    throw std::invalid_argument("an EEPROM image of " + std::to_string(bytes.size()) +
                                " bytes; the ATmega2560's has " +
                                std::to_string(atmega2560::kEepromSize));
  }
  std::vector<uint8_t> copy = bytes;  // simavr's descriptor takes a non-const pointer
  avr_eeprom_desc_t desc{};
  desc.ee = copy.data();
  desc.offset = 0;
  desc.size = static_cast<uint32_t>(copy.size());
  avr_ioctl(avr_, AVR_IOCTL_EEPROM_SET, &desc);
}

bool AvrMachine::hang_main_loop() {
  if (running_ == nullptr) return false;
  avr_->pc = stop_program_address_;
  return true;
}

void AvrMachine::host_write(const uint8_t* bytes, size_t size) {
  to_controller_.insert(to_controller_.end(), bytes, bytes + size);
}

std::vector<uint8_t> AvrMachine::host_read() {
  std::vector<uint8_t> out(to_host_.begin(), to_host_.end());
  to_host_.clear();
  return out;
}

void AvrMachine::on_mcu_reset() {
  // The reset vector (the bootloader's with one): a watchdog (or injected) reset; the firmware
  // starts from scratch.
  const bool was_live = probe_live_;
  after_reset();
  if (was_live || bootloader_) ++boots_;  // with a bootloader, every start counts
}

void AvrMachine::run_until(uint64_t cycle) {
  while (avr_->cycle < cycle) {
    const avr_flashaddr_t before = avr_->pc;
    const int state = avr_run(avr_);
    if (state == cpu_Done || state == cpu_Crashed) {
      // The image stopped for good (simavr's view of a crash): what a real part does after a
      // watchdog reset is to start again, so do that.
      avr_reset(avr_);
    }
    // Not a reset: an erased application section run through to the bootloader's first word.
    const bool fell_through = bootloader_ && before + 2 == avr_->reset_pc;
    if (avr_->pc == avr_->reset_pc && !fell_through) on_mcu_reset();
    if (bootloader_ && avr_->pc == 0) on_application_start();
    if (running_ != nullptr) {
      time_control_pass();
      time_encoder_isr();
    }
  }
}

void AvrMachine::run_cycles(uint64_t cycles) { run_until(avr_->cycle + cycles); }

void AvrMachine::feed_uart() {
  while (!to_controller_.empty() && !uart_xoff_ && avr_->cycle >= next_rx_cycle_) {
    avr_raise_irq(irqs_->uart_in, to_controller_.front());
    to_controller_.pop_front();
    next_rx_cycle_ = (baud_ == 0 ? avr_->cycle : std::max(next_rx_cycle_, avr_->cycle)) +
                     (baud_ == 0 ? 0 : cycles_per_byte_);
  }
}

void AvrMachine::advance_cycles(uint64_t cycles) {
  const uint64_t end = avr_->cycle + cycles;
  while (avr_->cycle < end) {
    feed_uart();
    run_until(std::min(end, avr_->cycle + kSubstepCycles));
    read_outputs();
    // The plant keeps the CPU's time: the cycles the encoder edges took count too.
    if (avr_->cycle < plant_cycle_) plant_cycle_ = avr_->cycle;
    plant_.advance(static_cast<double>(avr_->cycle - plant_cycle_) / kCpuHz);
    plant_cycle_ = avr_->cycle;
    drive_switches();
    drive_encoders();
  }
}

void AvrMachine::step() {
  advance_cycles(kCyclesPerMs);
  poll_probe();
  ++elapsed_ms_;
}

void AvrMachine::run_ms(uint32_t ms) {
  for (uint32_t i = 0; i < ms; ++i) step();
}

}  // namespace autoseal::sim
