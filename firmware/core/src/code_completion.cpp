// Code completion: which queued codes the carriage has executed, judged from the encoders against
// each code's lattice target (blended codes are done once passed, the last code and stop-and-go
// codes only at rest on target), their removal from the queue and the CodeDone observer. It does
// not move the reference or check safety limits (controller_safety.cpp). One class with the
// other parts (controller.h), split by concern into files.
#include "autoseal/core/controller.h"
#include "autoseal/core/fixed_point.h"

namespace autoseal {
namespace core {

namespace {

// What code_reached() asks of each axis.
struct ReachLimits {
  int32_t tolerance;         // a moving axis may be this short of its target, a still one this off
  int32_t settle_tolerance;  // settling: within this of the target
  int32_t settle_speed_q8;   // and at most this fast
  bool settle;               // the code ends at rest on its target
};

// One axis of code_reached(): `error` is measured minus target (counts), `direction` and `next`
// the axis's step in this code and in the next, `speed_q8` its measured speed. Out of line: one
// copy for both axes.
__attribute__((noinline)) bool axis_reached(int32_t error, int8_t direction, int8_t next,
                                            int32_t speed_q8, const ReachLimits& limits) {
  if (limits.settle) {
    return !magnitude_exceeds(error, limits.settle_tolerance) &&
           !magnitude_exceeds(speed_q8, limits.settle_speed_q8);
  }
  // A moving axis has reached its target, or passed it. Still in this code but moving in the
  // next: at the target or already on its way.
  const int8_t toward = direction != 0 ? direction : next;
  if (toward > 0) return error >= -limits.tolerance;
  if (toward < 0) return error <= limits.tolerance;
  return !magnitude_exceeds(error, limits.tolerance);
}

}  // namespace

bool Controller::code_reached(uint32_t index, LatticePoint target, bool settle) const {
  const StepDelta d = step_delta(queue_.at(index));
  const bool has_next = index + 1 < queue_.next_index();
  const StepDelta next = has_next ? step_delta(queue_.at(index + 1)) : StepDelta{0, 0};
  const int32_t cps = counts_per_step_;
  // The job's last code lands within half the tolerance at a quarter of the settle speed: the
  // motors go off right after it, and a closed path must end where it began.
  const uint8_t last = index + 1 == end_index_ ? 1 : 0;
  const ReachLimits limits = {config_.tolerance_counts, config_.tolerance_counts >> last,
                              config_.settle_speed_counts << (8 - 2 * last), settle};
  return axis_reached(measured_x() - target.x * cps, d.dx, next.dx, servo_x_.velocity_q8(),
                      limits) &&
         axis_reached(measured_y() - target.y * cps, d.dy, next.dy, servo_y_.velocity_q8(),
                      limits);
}

__attribute__((noinline)) void Controller::complete_codes() {
  // Codes the reference has passed, oldest first. If the carriage has reached a later one it has
  // been through the earlier ones too (a reversal it turned short of, say): they complete with
  // it, so completion can never stall behind a code the carriage missed by a hair.
  const uint32_t first = queue_.done_index();
  const uint32_t passed = reference_.index();
  LatticePoint target = done_position_;
  uint32_t reached_end = first;
  LatticePoint reached_target = target;
  for (uint32_t index = first; index < passed; ++index) {
    const StepDelta d = step_delta(queue_.at(index));
    target.x += d.dx;
    target.y += d.dy;
    // The job's last code, and every code in stop-and-go mode, ends at rest on its target.
    const bool settle = !config_.blend || index + 1 == end_index_;
    if (code_reached(index, target, settle)) {
      reached_end = index + 1;
      reached_target = target;
    }
  }
  for (uint32_t index = first; index < reached_end; ++index) {
    const DirectionCode code = queue_.at(index);
    const StepDelta d = step_delta(code);
    done_position_.x += d.dx;
    done_position_.y += d.dy;
    queue_.pop();
    if (observer_ != nullptr) {
      const LatticePoint machine = {job_start_.x + done_position_.x, job_start_.y + done_position_.y};
      const CodeDone done = {index, code, machine, machine_x_counts(), machine_y_counts(), tick_};
      observer_(observer_context_, done);
    }
  }
  if (reached_end != first) save_carry();
  if (done_position_.x != reached_target.x || done_position_.y != reached_target.y) {
    enter_fault(FaultCode::kInternal, InternalFault::kCompletionMismatch);
  }
}

}  // namespace core
}  // namespace autoseal
