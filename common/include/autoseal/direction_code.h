// Direction codes 0..8: one lattice step of the tool, its X/Y deltas and the motor commands for it.
// The single definition shared by sealpath, sealsend, the firmware and the simulator.
// The table follows ../shared/notes/domain.md, which corrects the paper's Table 1 (codes 4 and 8
// are swapped there; 4 is +X as in the paper's Table 2 and worked example).
#ifndef AUTOSEAL_DIRECTION_CODE_H
#define AUTOSEAL_DIRECTION_CODE_H

#include <stdint.h>

namespace autoseal {

// Cartesian frame: X to the right, Y up. Code 0 means no move.
enum class DirectionCode : uint8_t {
  kStop = 0,
  kNorthWest = 1,
  kNorth = 2,
  kNorthEast = 3,
  kEast = 4,
  kSouthEast = 5,
  kSouth = 6,
  kSouthWest = 7,
  kWest = 8,
};

constexpr uint8_t kDirectionCodeCount = 9;

enum class MotorCommand : int8_t { kReverse = -1, kOff = 0, kForward = 1 };

struct StepDelta {
  int8_t dx;
  int8_t dy;
};

struct DirectionCodeEntry {
  StepDelta delta;
  MotorCommand motor_x;
  MotorCommand motor_y;
  char compass[3];
};

// Indexed by the code's value. Forward = the positive axis direction.
constexpr DirectionCodeEntry kDirectionCodeTable[kDirectionCodeCount] = {
    {{0, 0}, MotorCommand::kOff, MotorCommand::kOff, "--"},
    {{-1, 1}, MotorCommand::kReverse, MotorCommand::kForward, "NW"},
    {{0, 1}, MotorCommand::kOff, MotorCommand::kForward, "N"},
    {{1, 1}, MotorCommand::kForward, MotorCommand::kForward, "NE"},
    {{1, 0}, MotorCommand::kForward, MotorCommand::kOff, "E"},
    {{1, -1}, MotorCommand::kForward, MotorCommand::kReverse, "SE"},
    {{0, -1}, MotorCommand::kOff, MotorCommand::kReverse, "S"},
    {{-1, -1}, MotorCommand::kReverse, MotorCommand::kReverse, "SW"},
    {{-1, 0}, MotorCommand::kReverse, MotorCommand::kOff, "W"},
};

constexpr bool is_direction_code(uint8_t value) { return value < kDirectionCodeCount; }

constexpr uint8_t to_value(DirectionCode code) { return static_cast<uint8_t>(code); }

// Caller must have checked is_direction_code(value).
constexpr DirectionCode direction_code_from_value(uint8_t value) {
  return static_cast<DirectionCode>(value);
}

constexpr const DirectionCodeEntry& entry_of(DirectionCode code) {
  return kDirectionCodeTable[to_value(code)];
}

constexpr StepDelta delta_of(DirectionCode code) { return entry_of(code).delta; }
constexpr MotorCommand motor_x_of(DirectionCode code) { return entry_of(code).motor_x; }
constexpr MotorCommand motor_y_of(DirectionCode code) { return entry_of(code).motor_y; }

// The code for a move of (dx, dy) in Cartesian steps (Y up). Returns false when the move is not
// one 8-connected step (|dx| > 1 or |dy| > 1); (0, 0) gives kStop.
constexpr bool code_for_delta(int dx, int dy, DirectionCode* out) {
  if (dx < -1 || dx > 1 || dy < -1 || dy > 1) {
    return false;
  }
  for (uint8_t value = 0; value < kDirectionCodeCount; ++value) {
    if (kDirectionCodeTable[value].delta.dx == dx && kDirectionCodeTable[value].delta.dy == dy) {
      *out = direction_code_from_value(value);
      return true;
    }
  }
  return false;
}

// The code for a move between two pixels of an image (row index grows downwards): the pixel
// delta's Y is negated first, as the paper's step 6 does.
constexpr bool code_for_pixel_step(int x0, int y0, int x1, int y1, DirectionCode* out) {
  return code_for_delta(x1 - x0, -(y1 - y0), out);
}

}  // namespace autoseal

#endif  // AUTOSEAL_DIRECTION_CODE_H
