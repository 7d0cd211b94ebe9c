#include "autoseal/sim/avr_machine.h"

#include <fcntl.h>
#include <gelf.h>
#include <libelf.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <stdexcept>

extern "C" {
#include <avr_ioport.h>
#include <avr_uart.h>
#include <sim_avr.h>
#include <sim_elf.h>
#include <sim_io.h>
#include <sim_irq.h>
}

#include "autoseal/byte_order.h"
#include "pins.h"
#include "probe.h"

namespace autoseal::sim {

namespace {

namespace pins = autoseal::mega2560;

constexpr uint32_t kCpuHz = pins::kCpuHz;
constexpr uint64_t kCyclesPerMs = kCpuHz / 1000;
constexpr uint64_t kSubstepCycles = 400;      // 25 us: plant, PWM and encoders update this often
constexpr uint64_t kEdgeSpacingCycles = 200;  // between two encoder edges in one substep

// Data-space addresses of the registers the harness reads (ATmega2560 datasheet, register
// summary; the same numbers as avr-libc's iomxx0_1.h).
constexpr uint16_t kPortA = 0x22;
constexpr uint16_t kTccr4a = 0xA0;
constexpr uint16_t kIcr4 = 0xA6;
constexpr uint16_t kOcr4a = 0xA8;
constexpr uint16_t kOcr4b = 0xAA;
constexpr uint8_t kCom4a1 = 1u << 7;
constexpr uint8_t kCom4b1 = 1u << 5;
constexpr uint16_t kRamStart = 0x200;
constexpr uint16_t kSpl = 0x5D;            // SPL, SPH follows
constexpr uint16_t kReturnRegister = 24;   // r24: a bool result (avr-gcc ABI)

// Vector numbers of the encoder interrupts on the ATmega2560 (INTn is vector n + 1).
constexpr uint32_t kEncoderVectorNumbers[4] = {3, 4, 5, 6};  // INT2, INT3, INT4, INT5
constexpr int kSregI = 7;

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

// The probe's fields are little-endian, as the protocol's: common/'s reader decodes both.
int32_t read_i32(const uint8_t* p) { return ByteReader(p, 4).i32(); }
uint16_t read_u16(const uint8_t* p) { return ByteReader(p, 2).u16(); }

}  // namespace

struct AvrMachine::Irqs {
  avr_irq_t* uart_in = nullptr;
  avr_irq_t* estop = nullptr;
  avr_irq_t* encoder[2][2] = {};  // [axis][A, B]
  pins::Pin encoder_pin[2][2] = {};
  // The levels the harness drives on input pins, per port. simavr re-derives an input pin from
  // its pull-up on every write to the PORT register (the firmware writes PORTA for the motor
  // directions, where the e-stop input lives) unless the pin is marked as externally driven.
  uint8_t external_mask[16] = {};
  uint8_t external_value[16] = {};
  // What elf_read_firmware allocated (flash image, symbols); ours to free, after the core is gone.
  elf_firmware_t firmware{};
};

namespace {

// Drives an input pin from outside, as a switch or an encoder does: the level sticks whatever
// the firmware writes to the port.
void drive_input(avr_t* avr, AvrMachine::Irqs& irqs, avr_irq_t* irq, const pins::Pin& pin,
                 uint32_t level) {
  const int port = pin.port - 'A';
  const uint8_t bit = static_cast<uint8_t>(1u << pin.bit);
  const uint8_t value = level ? static_cast<uint8_t>(irqs.external_value[port] | bit)
                              : static_cast<uint8_t>(irqs.external_value[port] & ~bit);
  if ((irqs.external_mask[port] & bit) == 0 || value != irqs.external_value[port]) {
    irqs.external_mask[port] = static_cast<uint8_t>(irqs.external_mask[port] | bit);
    irqs.external_value[port] = value;
    avr_ioport_external_t external{};
    external.name = static_cast<unsigned long>(pin.port) & 0x7F;
    external.mask = irqs.external_mask[port];
    external.value = irqs.external_value[port];
    avr_ioctl(avr, static_cast<uint32_t>(AVR_IOCTL_IOPORT_SET_EXTERNAL(pin.port)), &external);
  }
  avr_raise_irq(irq, level);
}

}  // namespace

AvrMachine::AvrMachine(const std::string& elf_path, const PlantParams& plant, uint32_t baud)
    : irqs_(std::make_unique<Irqs>()),
      plant_(plant),
      baud_(baud),
      cycles_per_byte_(baud == 0 ? 1 : static_cast<uint64_t>(kCpuHz) * 10 / baud) {
  bool found = false;
  const uint32_t probe = elf_symbol(elf_path, pins::kProbeSymbol, &found);
  if (!found) {
    throw std::runtime_error(elf_path + ": not a sealfw image (no " + pins::kProbeSymbol +
                             " symbol, or not a readable ELF file)");
  }
  probe_address_ = static_cast<uint16_t>(probe & 0xFFFF);  // data space is 0x800000 + address
  stop_program_address_ = elf_symbol(elf_path, "__stop_program", &found);
  if (!found) throw std::runtime_error(elf_path + ": no __stop_program symbol");
  control_pass_address_ = elf_symbol(elf_path, pins::kControlPassSymbol, &found);
  if (!found) throw std::runtime_error(elf_path + ": no " + pins::kControlPassSymbol + " symbol");
  heap_start_ = static_cast<uint16_t>(elf_symbol(elf_path, "__heap_start", &found) & 0xFFFF);
  if (!found) heap_start_ = 0;

  elf_firmware_t& firmware = irqs_->firmware;
  // simavr's loader prints progress on stdout, where sealsim's first line must be the pty path.
  std::fflush(stdout);
  const int saved_stdout = ::dup(STDOUT_FILENO);
  const int null_fd = ::open("/dev/null", O_WRONLY);
  if (saved_stdout >= 0 && null_fd >= 0) ::dup2(null_fd, STDOUT_FILENO);
  const int loaded = elf_read_firmware(elf_path.c_str(), &firmware);
  std::fflush(stdout);
  if (saved_stdout >= 0) {
    ::dup2(saved_stdout, STDOUT_FILENO);
    ::close(saved_stdout);
  }
  if (null_fd >= 0) ::close(null_fd);
  if (loaded != 0) {
    throw std::runtime_error(elf_path + ": simavr cannot load it");
  }
  avr_ = avr_make_mcu_by_name("atmega2560");
  if (avr_ == nullptr) throw std::runtime_error("simavr has no atmega2560 core");
  avr_init(avr_);
  avr_->frequency = kCpuHz;
  avr_->log = 0;  // simavr's own console messages would end up in sealsim's stdout
  avr_load_firmware(avr_, &firmware);
  for (int i = 0; i < 4; ++i) encoder_vectors_[i] = kEncoderVectorNumbers[i] * avr_->vector_size * 2;

  uint32_t flags = 0;
  avr_ioctl(avr_, AVR_IOCTL_UART_GET_FLAGS('0'), &flags);
  flags &= ~static_cast<uint32_t>(AVR_UART_FLAG_STDIO);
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
  set_estop(false);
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
  elf_firmware_t& firmware = irqs_->firmware;
  std::free(firmware.flash);
  std::free(firmware.eeprom);
  std::free(firmware.fuse);
  std::free(firmware.lockbits);
  for (uint32_t i = 0; i < firmware.symbolcount; ++i) std::free(firmware.symbol[i]);
  std::free(firmware.symbol);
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

namespace {
constexpr uint8_t kStackPaint = 0xC5;
}

void AvrMachine::paint_stack() {
  if (heap_start_ < kRamStart || heap_start_ > avr_->ramend) return;
  for (uint32_t a = heap_start_; a <= avr_->ramend; ++a) avr_->data[a] = kStackPaint;
  stack_painted_ = true;
}

RamUse AvrMachine::ram_use() const {
  RamUse use;
  if (heap_start_ >= kRamStart) use.static_bytes = heap_start_ - kRamStart;
  if (!stack_painted_) return use;
  uint32_t a = heap_start_;
  while (a <= avr_->ramend && avr_->data[a] == kStackPaint) ++a;
  use.free_bytes = a - heap_start_;
  use.stack_max_bytes = avr_->ramend + 1u - a;
  return use;
}

void AvrMachine::after_reset() {
  // RAM survives a reset, the probe's magic too until the C runtime clears .bss a few thousand
  // cycles later: clear it now (as the runtime will) so old records are never read as new ones.
  avr_->data[probe_address_ + pins::kProbeMagic] = 0;
  avr_->data[probe_address_ + pins::kProbeMagic + 1] = 0;
  // The reset returned the ports to their power-on state: drive the switch and encoder pins
  // again at the levels they really have.
  std::memset(irqs_->external_mask, 0, sizeof irqs_->external_mask);
  const auto redrive = [this](avr_irq_t* irq, const pins::Pin& pin, uint32_t level) {
    avr_raise_irq(irq, level ? 0 : 1);
    drive_input(avr_, *irqs_, irq, pin, level);
  };
  redrive(irqs_->estop, pins::kEmergencyStop, estop_asserted_ ? 0 : 1);
  for (int axis = 0; axis < 2; ++axis) {
    const uint8_t state = pins::kQuadratureSequence[emitted_count_[axis] & 3];
    redrive(irqs_->encoder[axis][0], irqs_->encoder_pin[axis][0], (state >> 1) & 1u);
    redrive(irqs_->encoder[axis][1], irqs_->encoder_pin[axis][1], state & 1u);
  }
}

void AvrMachine::reset(ResetCause) {
  stack_painted_ = false;
  avr_reset(avr_);
  after_reset();
  ++boots_;
  probe_live_ = false;
  probe_seen_ = 0;
  in_encoder_isr_ = false;
  to_controller_.clear();
  uart_xoff_ = false;
  read_outputs();
}

void AvrMachine::hang_main_loop() { avr_->pc = stop_program_address_; }

void AvrMachine::set_estop(bool asserted) {
  estop_asserted_ = asserted;
  drive_input(avr_, *irqs_, irqs_->estop, pins::kEmergencyStop, asserted ? 0 : 1);
}

bool AvrMachine::valve_open() const {
  return (data(kPortA) & (1u << pins::kValve.bit)) != 0;
}

bool AvrMachine::booted() const {
  const uint8_t* p = avr_->data + probe_address_ + pins::kProbeMagic;
  return read_u16(p) == pins::kProbeMagicValue;
}

void AvrMachine::host_write(const uint8_t* bytes, size_t size) {
  to_controller_.insert(to_controller_.end(), bytes, bytes + size);
}

std::vector<uint8_t> AvrMachine::host_read() {
  std::vector<uint8_t> out(to_host_.begin(), to_host_.end());
  to_host_.clear();
  return out;
}

void AvrMachine::run_until(uint64_t cycle) {
  while (avr_->cycle < cycle) {
    const int state = avr_run(avr_);
    if (state == cpu_Done || state == cpu_Crashed) {
      // The image stopped for good (simavr's view of a crash): what a real part does after a
      // watchdog reset is to start again, so do that.
      avr_reset(avr_);
    }
    if (avr_->pc == 0) {
      // The reset vector: a watchdog (or injected) reset; the firmware starts from scratch.
      after_reset();
      if (probe_live_) ++boots_;
      probe_live_ = false;
      in_control_pass_ = false;
      last_pass_cycle_ = 0;
      probe_seen_ = 0;
      in_encoder_isr_ = false;
    }
    time_control_pass();
    if (in_encoder_isr_) {
      if (avr_->sreg[kSregI]) {
        const uint64_t spent = avr_->cycle - isr_start_;
        if (spent > cost_.encoder_isr_cycles_max) cost_.encoder_isr_cycles_max = static_cast<uint32_t>(spent);
        ++cost_.encoder_isr_count;
        in_encoder_isr_ = false;
      }
    } else {
      for (uint32_t vector : encoder_vectors_) {
        if (avr_->pc == vector) {
          // The CPU has taken the interrupt: 5 cycles of response already spent.
          isr_start_ = avr_->cycle - 5;
          in_encoder_isr_ = true;
          break;
        }
      }
    }
  }
}

uint16_t AvrMachine::stack_pointer() const {
  return static_cast<uint16_t>(data(kSpl) | data(kSpl + 1) << 8);
}

void AvrMachine::time_control_pass() {
  if (in_control_pass_) {
    // Back in the caller once the call's 3-byte return address is popped (ISRs only push more).
    if (stack_pointer() >= pass_stack_ + 3) {
      in_control_pass_ = false;
      if (data(kReturnRegister) != 0) {  // a control period ran
        const uint32_t spent = static_cast<uint32_t>(avr_->cycle - pass_entry_cycle_);
        cost_.loop_cycles_last = spent;
        cost_.loop_cycles_max = std::max(cost_.loop_cycles_max, spent);
      }
    }
    return;
  }
  if (avr_->pc == control_pass_address_) {
    if (last_pass_cycle_ != 0) {
      const uint32_t pass = static_cast<uint32_t>(avr_->cycle - last_pass_cycle_);
      cost_.pass_cycles_max = std::max(cost_.pass_cycles_max, pass);
    }
    last_pass_cycle_ = avr_->cycle;
    pass_entry_cycle_ = avr_->cycle;
    pass_stack_ = stack_pointer();
    in_control_pass_ = true;
  }
}

void AvrMachine::run_cycles(uint64_t cycles) { run_until(avr_->cycle + cycles); }

void AvrMachine::read_outputs() {
  const uint8_t port_a = data(kPortA);
  const uint8_t tccr4a = data(kTccr4a);
  const uint32_t top = static_cast<uint32_t>(data(kIcr4) | data(kIcr4 + 1) << 8) + 1;
  const uint16_t ocr[2] = {static_cast<uint16_t>(data(kOcr4a) | data(kOcr4a + 1) << 8),
                           static_cast<uint16_t>(data(kOcr4b) | data(kOcr4b + 1) << 8)};
  const bool connected[2] = {(tccr4a & kCom4a1) != 0, (tccr4a & kCom4b1) != 0};
  const uint8_t forward[2] = {pins::kMotorXIn1.bit, pins::kMotorYIn3.bit};
  const uint8_t reverse[2] = {pins::kMotorXIn2.bit, pins::kMotorYIn4.bit};
  const int pwm_max = plant_.params().motor.pwm_max;
  for (int axis = 0; axis < 2; ++axis) {
    const bool fwd = (port_a >> forward[axis]) & 1u;
    const bool rev = (port_a >> reverse[axis]) & 1u;
    int drive = 0;
    if (connected[axis] && ocr[axis] > 0 && fwd != rev && top > 1) {
      const uint32_t duty = std::min<uint32_t>(ocr[axis], top);
      drive = static_cast<int>((duty * static_cast<uint32_t>(pwm_max) + top / 2) / top);
      if (rev) drive = -drive;
    }
    drive_[axis] = drive;
    plant_.set_drive(static_cast<Axis>(axis), drive);
  }
}

void AvrMachine::drive_encoders() {
  for (int axis = 0; axis < 2; ++axis) {
    const int32_t target = plant_.encoder_count(static_cast<Axis>(axis));
    while (emitted_count_[axis] != target) {
      emitted_count_[axis] += target > emitted_count_[axis] ? 1 : -1;
      const uint8_t state = pins::kQuadratureSequence[emitted_count_[axis] & 3];
      // Gray code: exactly one channel changes; raising both is harmless for the unchanged one.
      drive_input(avr_, *irqs_, irqs_->encoder[axis][0], irqs_->encoder_pin[axis][0], (state >> 1) & 1u);
      drive_input(avr_, *irqs_, irqs_->encoder[axis][1], irqs_->encoder_pin[axis][1], state & 1u);
      if (emitted_count_[axis] != target) run_cycles(kEdgeSpacingCycles);
    }
  }
}

void AvrMachine::feed_uart() {
  while (!to_controller_.empty() && !uart_xoff_ && avr_->cycle >= next_rx_cycle_) {
    avr_raise_irq(irqs_->uart_in, to_controller_.front());
    to_controller_.pop_front();
    next_rx_cycle_ = (baud_ == 0 ? avr_->cycle : std::max(next_rx_cycle_, avr_->cycle)) +
                     (baud_ == 0 ? 0 : cycles_per_byte_);
  }
}

uint32_t AvrMachine::probe_u32(size_t offset) const {
  return static_cast<uint32_t>(read_i32(avr_->data + probe_address_ + offset));
}

void AvrMachine::poll_probe() {
  if (!booted()) return;
  const uint8_t* probe = avr_->data + probe_address_;
  if (!probe_live_) {
    probe_live_ = true;
    probe_seen_ = probe[pins::kProbeWriteCount];
  }
  cost_.missed_ticks = read_u16(probe + pins::kProbeMissedTicks);
  const uint8_t written = probe[pins::kProbeWriteCount];
  while (probe_seen_ != written) {
    const uint8_t* record = probe + pins::kProbeRing +
                            (probe_seen_ % pins::kProbeRecords) * pins::kProbeRecordSize;
    core::CodeDone done{};
    done.index = static_cast<uint32_t>(read_i32(record + pins::kProbeRecordIndex));
    done.code = direction_code_from_value(record[pins::kProbeRecordCode] % kDirectionCodeCount);
    done.target.x = read_i32(record + pins::kProbeRecordTargetX);
    done.target.y = read_i32(record + pins::kProbeRecordTargetY);
    done.measured_x = read_i32(record + pins::kProbeRecordMeasuredX);
    done.measured_y = read_i32(record + pins::kProbeRecordMeasuredY);
    done.tick = static_cast<uint32_t>(elapsed_ms_);
    ++probe_seen_;
    if (code_done_) code_done_(done);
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
