// Code completion: which queued codes the carriage has executed, judged from the encoders against
// each code's lattice target (blended codes are done once passed, the last code and stop-and-go
// codes only at rest on target), their removal from the queue and the CodeDone observer. It does
// not move the reference or check safety limits (controller_safety.cpp). One class with the
// other parts (controller.h), split by concern into files.
#include "autoseal/core/controller.h"
#include "autoseal/core/fixed_point.h"

namespace autoseal {
namespace core {

bool Controller::code_reached(uint32_t index, LatticePoint target, bool settle) const {
  const StepDelta d = step_delta(queue_.at(index));
  const bool has_next = index + 1 < queue_.next_index();
  const StepDelta next = has_next ? step_delta(queue_.at(index + 1)) : StepDelta{0, 0};
  const int32_t cps = counts_per_step_;
  const int32_t error[2] = {measured_x() - target.x * cps, measured_y() - target.y * cps};
  const int32_t direction[2] = {d.dx, d.dy};
  const int32_t next_direction[2] = {next.dx, next.dy};
  const int32_t speed[2] = {servo_x_.velocity_q8(), servo_y_.velocity_q8()};
  // The job's last code lands within half the tolerance at a quarter of the settle speed: the
  // motors go off right after it, and a closed path must end where it began.
  const uint8_t last = index + 1 == end_index_ ? 1 : 0;
  const int32_t settle_tolerance = config_.tolerance_counts >> last;
  const int32_t settle_speed_q8 = config_.settle_speed_counts << (8 - 2 * last);
  for (int axis = 0; axis < 2; ++axis) {
    if (settle) {
      if (magnitude_exceeds(error[axis], settle_tolerance)) return false;
      if (magnitude_exceeds(speed[axis], settle_speed_q8)) return false;
    } else if (direction[axis] != 0) {
      // A moving axis has reached its target, or passed it.
      if (error[axis] * direction[axis] < -config_.tolerance_counts) return false;
    } else if (next_direction[axis] != 0) {
      // Still in this code, moving in the next: at the target or already on its way.
      if (error[axis] * next_direction[axis] < -config_.tolerance_counts) return false;
    } else if (magnitude_exceeds(error[axis], config_.tolerance_counts)) {
      return false;
    }
  }
  return true;
}

void Controller::complete_codes() {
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
