// The firmware's costs, measured on the running image: the control pass timed from its entry to
// its return (sealfw_control_pass), the main-loop pass between two entries, the rest of a pass
// from that return to the next entry, each encoder ISR from its vector to RETI, and RAM use from
// the painted stack. Observations only: nothing here changes what the image does (the time loop
// calls in, avr_machine.cpp).
#include <algorithm>
#include <iterator>
#include <string>
#include <unordered_map>

#include "elf_symbols.h"

#include "atmega2560.h"

namespace autoseal::sim {

namespace {

using namespace atmega2560;
constexpr uint8_t kStackPaint = 0xC5;
// The ATmega2560's interrupt vector table: 57 vectors of 4 bytes from address 0.
constexpr uint32_t kVectorTableBytes = 57 * 4;

}  // namespace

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

uint16_t AvrMachine::stack_pointer() const {
  return static_cast<uint16_t>(data(kSpl) | data(kSpl + 1) << 8);
}

void AvrMachine::time_control_pass() {
  if (in_control_pass_) {
    if (profiling_) {
      if (!in_pass_isr_) pass_profile_[profile_pc_] += static_cast<uint32_t>(avr_->cycle - profile_cycle_);
      profile_pc_ = avr_->pc;
      profile_cycle_ = avr_->cycle;
    }
    // The interrupts that hit the pass: from the vector (5 cycles of response already spent)
    // until the I flag is set again (RETI).
    if (in_pass_isr_) {
      if (avr_->sreg[kSregI]) {
        pass_isr_cycles_ += avr_->cycle - pass_isr_start_;
        in_pass_isr_ = false;
      }
    } else if (avr_->pc < kVectorTableBytes && avr_->pc % 4 == 0 && !avr_->sreg[kSregI]) {
      pass_isr_start_ = avr_->cycle - 5;
      in_pass_isr_ = true;
    }
    // Back in the caller once the call's 3-byte return address is popped (ISRs only push more).
    if (stack_pointer() >= pass_stack_ + 3) {
      in_control_pass_ = false;
      pass_return_cycle_ = avr_->cycle;
      if (profiling_) rest_profile_.clear();
      if (data(kReturnRegister) != 0) {  // a control period ran
        const uint32_t spent = static_cast<uint32_t>(avr_->cycle - pass_entry_cycle_);
        cost_.loop_cycles_last = spent;
        cost_.loop_cycles_max = std::max(cost_.loop_cycles_max, spent);
        const uint32_t own = spent - static_cast<uint32_t>(std::min<uint64_t>(pass_isr_cycles_, spent));
        cost_.loop_cycles_own_max = std::max(cost_.loop_cycles_own_max, own);
        if (profiling_ && own > longest_profiled_) {
          longest_profiled_ = own;
          longest_profile_.swap(pass_profile_);
        }
      }
    }
    return;
  }
  if (profiling_ && pass_return_cycle_ != 0) {
    rest_profile_[profile_pc_] += static_cast<uint32_t>(avr_->cycle - profile_cycle_);
    profile_pc_ = avr_->pc;
    profile_cycle_ = avr_->cycle;
  }
  if (avr_->pc == control_pass_address_) {
    if (last_pass_cycle_ != 0) {
      const uint32_t pass = static_cast<uint32_t>(avr_->cycle - last_pass_cycle_);
      cost_.pass_cycles_max = std::max(cost_.pass_cycles_max, pass);
    }
    last_pass_cycle_ = avr_->cycle;
    if (pass_return_cycle_ != 0) {
      const uint32_t after = static_cast<uint32_t>(avr_->cycle - pass_return_cycle_);
      cost_.after_pass_cycles_max = std::max(cost_.after_pass_cycles_max, after);
      if (profiling_ && after > longest_rest_profiled_) {
        longest_rest_profiled_ = after;
        longest_rest_profile_.swap(rest_profile_);
      }
    }
    pass_entry_cycle_ = avr_->cycle;
    pass_stack_ = stack_pointer();
    pass_isr_cycles_ = 0;
    in_pass_isr_ = false;
    in_control_pass_ = true;
    if (profiling_) {
      pass_profile_.clear();
      profile_pc_ = avr_->pc;
      profile_cycle_ = avr_->cycle;
    }
  }
}

std::vector<FunctionCycles> AvrMachine::longest_pass_by_function() const {
  return by_function(longest_profile_);
}

std::vector<FunctionCycles> AvrMachine::longest_rest_by_function() const {
  return by_function(longest_rest_profile_);
}

std::vector<FunctionCycles> AvrMachine::by_function(
    const std::unordered_map<uint32_t, uint32_t>& profile) const {
  std::vector<FunctionCycles> out;
  if (running_ == nullptr || profile.empty()) return out;
  const std::vector<ElfFunction> functions = elf_functions(running_->elf);
  std::unordered_map<std::string, uint32_t> by_name;
  for (const auto& [pc, cycles] : profile) {
    auto f = std::upper_bound(functions.begin(), functions.end(), pc,
                              [](uint32_t a, const ElfFunction& e) { return a < e.address; });
    const bool inside = f != functions.begin() && pc < std::prev(f)->address + std::prev(f)->size;
    by_name[inside ? std::prev(f)->name : "?"] += cycles;
  }
  for (const auto& [name, cycles] : by_name) out.push_back({name, cycles});
  std::sort(out.begin(), out.end(), [](const FunctionCycles& a, const FunctionCycles& b) {
    return a.cycles != b.cycles ? a.cycles > b.cycles : a.function < b.function;
  });
  return out;
}

void AvrMachine::time_encoder_isr() {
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

}  // namespace autoseal::sim
