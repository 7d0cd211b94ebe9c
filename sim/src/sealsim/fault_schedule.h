// sealsim's scheduled events on the controller: the reset and the main-loop hang after a given
// code (--reset-at-index, --hang-at-index), the e-stop at a code or a simulated time
// (--estop-at-index, --estop-at) and the limit-switch faults at a simulated time
// (--switch-fault SWITCH=KIND@S; those from power-up are plant parameters); each fires once. It is not the byte faults on the link
// (pty_link.h, fault_injector.h), and it does not decide what a reset does (the Machine does).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "autoseal/sim/machine.h"

namespace autoseal::sim {

struct TimedSwitchFault {
  LimitSwitch which;
  SwitchFault fault;
  double at_s;
};

struct FaultPlan {
  std::optional<uint32_t> reset_at_index;  // right after code N-1 completes
  std::optional<uint32_t> hang_at_index;   // right after code N-1 completes (image only)
  std::optional<uint32_t> estop_at_index;  // right after code N-1 completes; stays pressed
  std::optional<double> estop_at_s;        // at S simulated seconds; stays pressed
  std::vector<TimedSwitchFault> switch_faults;  // each at its time; stays
};

class FaultSchedule {
 public:
  explicit FaultSchedule(const FaultPlan& plan) : plan_(plan) {}

  // Code `index` completed (from the machine's code-done callback): an e-stop due now is pressed
  // at once; a reset or hang due now waits for inject_due(), outside the callback.
  void code_done(uint32_t index, Machine& machine);
  // Once per simulated millisecond: the e-stop and the switch faults by time.
  void tick(Machine& machine);
  // Injects the reset (or else the hang) that came due; true if one was injected.
  bool inject_due(Machine& machine);

  uint32_t resets() const { return resets_; }
  uint32_t hangs() const { return hangs_; }
  std::optional<double> estop_at_s() const { return estop_at_s_; }
  // "X-min never at 1.500 s", one per switch fault injected so far.
  const std::vector<std::string>& switch_faults_injected() const { return switch_faults_injected_; }

 private:
  void press_estop(Machine& machine);

  FaultPlan plan_;
  bool reset_due_ = false, reset_injected_ = false;
  bool hang_due_ = false, hang_injected_ = false;
  bool estop_pressed_ = false;
  uint32_t resets_ = 0;
  uint32_t hangs_ = 0;
  std::optional<double> estop_at_s_;
  std::vector<bool> switch_fault_done_;
  std::vector<std::string> switch_faults_injected_;
};

}  // namespace autoseal::sim
