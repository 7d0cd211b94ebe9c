// The reset, hang and e-stop that sealsim injects once each (see fault_schedule.h).
#include "fault_schedule.h"

#include <cstdio>

#include "table_options.h"

namespace autoseal::sim {

void FaultSchedule::press_estop(Machine& machine) {
  machine.set_estop(true);
  estop_pressed_ = true;
  estop_at_s_ = machine.time_s();
}

void FaultSchedule::code_done(uint32_t index, Machine& machine) {
  const uint32_t next = index + 1;
  if (plan_.reset_at_index && !reset_injected_ && next == *plan_.reset_at_index) {
    reset_due_ = reset_injected_ = true;
  }
  if (plan_.hang_at_index && !hang_injected_ && next == *plan_.hang_at_index) {
    hang_due_ = hang_injected_ = true;
  }
  if (plan_.estop_at_index && !estop_pressed_ && next == *plan_.estop_at_index) {
    press_estop(machine);
  }
}

void FaultSchedule::tick(Machine& machine) {
  if (plan_.estop_at_s && !estop_pressed_ && machine.time_s() >= *plan_.estop_at_s) {
    press_estop(machine);
  }
  switch_fault_done_.resize(plan_.switch_faults.size(), false);
  for (size_t i = 0; i < plan_.switch_faults.size(); ++i) {
    const TimedSwitchFault& f = plan_.switch_faults[i];
    if (switch_fault_done_[i] || machine.time_s() < f.at_s) continue;
    machine.set_switch_fault(f.which, f.fault);
    switch_fault_done_[i] = true;
    char line[80];
    std::snprintf(line, sizeof line, "%s %s at %.3f s", switch_name(f.which),
                  switch_fault_option_name(f.fault), machine.time_s());
    switch_faults_injected_.emplace_back(line);
  }
}

bool FaultSchedule::inject_due(Machine& machine) {
  if (!reset_due_ && !hang_due_) return false;
  if (reset_due_) {
    ++resets_;
    machine.reset(ResetCause::kSimulated);
  } else {
    ++hangs_;
    machine.hang_main_loop();
  }
  reset_due_ = hang_due_ = false;
  return true;
}

}  // namespace autoseal::sim
