// The real firmware image (sealfw.elf) running in simavr on a simulated ATmega2560, wired to the
// same plant model as sealsim by the pin map of firmware/boards/mega2560/pins.h: PWM duty and
// direction pins in, quadrature edges out, e-stop, limit switches (the plant's) and operator
// buttons in, valve and nozzle out, UART0 bridged to byte queues at the emulated baud rate. The hardware-in-the-loop counterpart of SimMachine, with the same calls.
#pragma once

#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <string>
#include <unordered_map>
#include <vector>

#include "autoseal/core/controller.h"
#include "autoseal/sim/plant.h"

struct avr_t;
struct avr_irq_t;

namespace autoseal::sim {

// Cycle costs of the firmware, measured in simulated CPU cycles (16 per microsecond).
struct FirmwareCost {
  // Timed by the harness around the image's sealfw_control_pass() (ISRs that hit it included).
  uint32_t loop_cycles_last = 0;  // the last control period: sensors, controller, actuators
  uint32_t loop_cycles_max = 0;   // the longest control period
  // The longest control period without the interrupts that hit it: the pass's own work, which
  // does not change with where the encoder edges and UART bytes happen to fall.
  uint32_t loop_cycles_own_max = 0;
  uint32_t pass_cycles_max = 0;   // the longest main-loop pass: a control period plus protocol
  // The longest stretch from a control pass's return to the next one's entry: the protocol work,
  // LED and watchdog of the rest of that main-loop pass (what can hold up the next tick).
  uint32_t after_pass_cycles_max = 0;
  uint32_t encoder_isr_cycles_max = 0;  // interrupt entry to RETI, the vector jump included
  uint64_t encoder_isr_count = 0;
  uint32_t missed_ticks = 0;
};

// Where one control pass spent its own cycles: the image's functions, the most cycles first.
struct FunctionCycles {
  std::string function;  // demangled; "?" for code outside every function symbol
  uint32_t cycles = 0;
};

// RAM use of the image, in bytes: static data (.data, .bss, .noinit) from the ELF's symbols and
// the deepest stack seen since paint_stack() (the painted pattern's first overwritten byte).
struct RamUse {
  uint32_t static_bytes = 0;
  uint32_t stack_max_bytes = 0;  // 0 when the stack was not painted
  uint32_t free_bytes = 0;       // never touched between the static data and the deepest stack
};

// What the simulated board holds at power-up.
struct AvrBoard {
  // The image in flash; empty: an erased application section (only with a bootloader).
  std::string firmware_elf;
  // The bootloader in the boot section (Intel HEX), started at every reset as the Mega's fuses
  // ask (BOOTRST programmed, a 4 KiB-word boot section at 0x3E000); empty: none, the chip starts
  // at 0 with the image.
  std::string bootloader_hex;
  // sealfw images that may be written through the bootloader. When the application starts, the
  // one whose program is what the flash holds (firmware_elf among them) gives the harness its
  // probe, control pass and RAM layout; with none, the image runs unobserved: no code-done
  // records, no cycle figures.
  std::vector<std::string> known_images;
};

// A sealfw image's addresses the harness uses, from its ELF symbols, and its program bytes from
// address 0, by which it is recognised in flash.
struct ImageSymbols {
  std::string elf;
  uint16_t probe = 0;
  uint32_t stop_program = 0;
  uint32_t control_pass = 0;
  uint16_t heap_start = 0;  // the linker's __heap_start; 0 when absent
  std::vector<uint8_t> program;
};

// Throws std::runtime_error naming the file when it is not a readable sealfw ELF image.
ImageSymbols read_image_symbols(const std::string& elf_path);

class AvrMachine {
 public:
  // Loads the image; throws std::runtime_error naming the file when it cannot (not an ELF, no
  // probe symbol: not a sealfw image).
  AvrMachine(const std::string& elf_path, const PlantParams& plant, uint32_t baud);
  // The board as `board` says (a bootloader, an image, both); throws std::runtime_error naming
  // the file that cannot be loaded, std::invalid_argument for a board with nothing to run.
  AvrMachine(const AvrBoard& board, const PlantParams& plant, uint32_t baud);
  ~AvrMachine();
  AvrMachine(const AvrMachine&) = delete;
  AvrMachine& operator=(const AvrMachine&) = delete;

  // The reset pin: the MCU restarts (motors off as every pin floats; RAM, queue and position
  // lost), the carriage stays where it is. The cause is the firmware's to read from MCUSR: EXTRF
  // for kExternal (the pin, as DTR pulls it), otherwise as simavr's reset leaves it.
  void reset(ResetCause cause);

  // One millisecond of simulated time (16 000 CPU cycles).
  void step();
  // A finer step for latency tests: `cycles` CPU cycles with the plant, pins and UART updated at
  // least every 400 cycles. Codes completed meanwhile are reported at the next step().
  void advance_cycles(uint64_t cycles);
  void run_ms(uint32_t ms);

  void host_write(const uint8_t* data, size_t size);
  void host_write(const std::vector<uint8_t>& bytes) { host_write(bytes.data(), bytes.size()); }
  std::vector<uint8_t> host_read();

  void set_estop(bool asserted);
  // The operator buttons held pressed now: core::kButton* bits (cycle start, feed hold, abort);
  // each pressed one pulls its pin low until a call releases it. The limit switches' pins follow
  // the plant (Plant::limit_input, bounce and faults included) by themselves.
  void set_buttons(uint8_t pressed);
  uint8_t buttons() const { return buttons_; }

  // The chip's EEPROM (simavr's, 4096 bytes): kept across reset() and watchdog resets, as on
  // the part. set_eeprom throws std::invalid_argument for another size; call it before the
  // first step() for the image to boot with those bytes.
  std::vector<uint8_t> eeprom() const;
  void set_eeprom(const std::vector<uint8_t>& bytes);
  void set_code_done(std::function<void(const core::CodeDone&)> fn) { code_done_ = std::move(fn); }

  // A hung main loop: the CPU jumps into the C runtime's final endless loop with interrupts on.
  // Nothing but the AVR watchdog can bring it back. False (nothing done) when the image running
  // is not a known one.
  bool hang_main_loop();
  // The known image the flash holds as it runs now (nullptr: none, or the bootloader is running
  // and the application has not started yet).
  const ImageSymbols* image() const { return running_; }
  // The known image whose program the flash holds now, running or not (nullptr: none of them).
  const ImageSymbols* image_in_flash() const;
  // The application section holds nothing but erased (0xFF) bytes.
  bool application_erased() const;
  bool has_bootloader() const { return bootloader_; }
  // The flash from address 0 up to the boot section: what a programmer wrote there.
  std::vector<uint8_t> application_flash() const;

  Plant& plant() { return plant_; }
  const Plant& plant() const { return plant_; }
  uint64_t elapsed_ms() const { return elapsed_ms_; }
  double time_s() const { return static_cast<double>(elapsed_ms_) / 1000.0; }
  uint64_t cycles() const;
  FirmwareCost cost() const { return cost_; }
  // From now on, keep where the longest control pass (its own work, as loop_cycles_own_max) and
  // the longest rest of a pass (after_pass_cycles_max: the protocol work, interrupts included)
  // spent their cycles, instruction by instruction; slows the simulation about threefold.
  void profile_longest_pass() { profiling_ = true; }
  // Those by function (empty when not profiling or none ran).
  std::vector<FunctionCycles> longest_pass_by_function() const;
  std::vector<FunctionCycles> longest_rest_by_function() const;
  // What the H-bridge gets now: signed drive -255..255 per axis (0: enable low, motor off).
  int drive_x() const { return drive_[0]; }
  int drive_y() const { return drive_[1]; }
  bool valve_open() const;
  bool nozzle_down() const;  // the nozzle-lift output (high = down)
  // What the image reads on its input pins now (its PINB): the limit switches that read high
  // (pressed or wire broken), as limit_switch_bit()s, and the buttons that read low (pressed), as
  // kButton* bits.
  uint8_t limit_pins() const;
  uint8_t button_pins_low() const;
  bool booted() const;  // the image has run its start-up and set the probe's magic
  uint32_t boots() const { return boots_; }  // MCU starts seen, watchdog resets included
  // Cycle of the last byte the UART sent (0: none yet).
  uint64_t last_uart_out_cycle() const { return last_uart_out_cycle_; }

  // Fills the RAM between the static data and the top of RAM with a pattern, for the stack's
  // high-water mark. Call before the first step(); valid until the next reset.
  void paint_stack();
  RamUse ram_use() const;

  struct Irqs;  // simavr's handles of the wired pins (public for src/'s helpers only)

 private:
  void load_bootloader(const std::string& hex_path);
  void on_mcu_reset();
  void on_application_start();
  // A new run of the image begins (a reset, or the bootloader's jump to it): the probe's magic
  // cleared, what the harness followed of the last run forgotten.
  void start_run();
  uint32_t application_end() const;  // the first byte after the application section
  void select_image(const ImageSymbols* image);
  void run_cycles(uint64_t cycles);
  void run_until(uint64_t cycle);
  void read_outputs();
  void after_reset();
  void drive_encoders();
  void drive_switches();
  void feed_uart();
  void poll_probe();
  void time_control_pass();
  void time_encoder_isr();
  uint16_t stack_pointer() const;
  uint8_t data(uint16_t address) const;
  uint32_t probe_u32(size_t offset) const;
  static void on_uart_out(::avr_irq_t* irq, uint32_t value, void* self);
  static void on_uart_xon(::avr_irq_t* irq, uint32_t value, void* self);
  static void on_uart_xoff(::avr_irq_t* irq, uint32_t value, void* self);

  avr_t* avr_ = nullptr;
  std::unique_ptr<Irqs> irqs_;
  Plant plant_;
  uint32_t baud_;
  uint64_t cycles_per_byte_;
  bool bootloader_ = false;
  std::vector<ImageSymbols> images_;
  const ImageSymbols* running_ = nullptr;  // one of images_, or none
  uint16_t probe_address_ = 0;
  uint16_t heap_start_ = 0;  // first byte after the static data (the linker's __heap_start)
  bool stack_painted_ = false;
  uint64_t last_uart_out_cycle_ = 0;
  uint64_t plant_cycle_ = 0;  // CPU cycle up to which the plant has been advanced
  bool estop_asserted_ = false;
  uint8_t buttons_ = 0;
  uint32_t stop_program_address_ = 0;
  uint32_t control_pass_address_ = 0;
  bool in_control_pass_ = false;
  uint16_t pass_stack_ = 0;
  uint64_t pass_entry_cycle_ = 0;
  uint64_t last_pass_cycle_ = 0;
  uint64_t pass_return_cycle_ = 0;  // 0: no control pass returned since boot
  uint64_t pass_isr_cycles_ = 0;    // in interrupts since the pass's entry
  uint64_t pass_isr_start_ = 0;
  bool in_pass_isr_ = false;
  bool profiling_ = false;
  uint32_t profile_pc_ = 0;  // the instruction whose cycles run from profile_cycle_
  uint64_t profile_cycle_ = 0;
  std::unordered_map<uint32_t, uint32_t> pass_profile_;  // byte address -> own cycles, this pass
  std::unordered_map<uint32_t, uint32_t> longest_profile_;
  uint32_t longest_profiled_ = 0;
  std::unordered_map<uint32_t, uint32_t> rest_profile_;  // the same, since the last pass returned
  std::unordered_map<uint32_t, uint32_t> longest_rest_profile_;
  uint32_t longest_rest_profiled_ = 0;
  // A profile's byte addresses summed by the image's function symbols, the costliest first.
  std::vector<FunctionCycles> by_function(const std::unordered_map<uint32_t, uint32_t>& profile) const;
  uint32_t encoder_vectors_[4] = {};  // byte addresses of the INT2..INT5 vector table entries
  std::deque<uint8_t> to_controller_;
  std::deque<uint8_t> to_host_;
  bool uart_xoff_ = false;
  uint64_t next_rx_cycle_ = 0;
  int32_t emitted_count_[2] = {0, 0};
  int drive_[2] = {0, 0};
  uint8_t probe_seen_ = 0;
  bool probe_live_ = false;
  uint64_t isr_start_ = 0;
  bool in_encoder_isr_ = false;
  FirmwareCost cost_;
  std::function<void(const core::CodeDone&)> code_done_;
  uint64_t elapsed_ms_ = 0;
  uint32_t boots_ = 0;
};

}  // namespace autoseal::sim
