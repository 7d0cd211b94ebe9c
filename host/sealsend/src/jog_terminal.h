// `sealsend jog`: jogging by hand from a terminal. Arrow keys or h/j/k/l move (left/down/up/right
// = -X/-Y/+Y/+X); 1, 2, 3 pick a step of 0.1, 1 or 10 mm; c switches to continuous jogging (a
// direction key starts moving that way until space, the same key again, or q; sealsend refreshes
// the controller's 200 ms dead-man while it runs); the live position is shown; q leaves. Before
// homing the controller allows only slow jogs (jog_unhomed_mm_s), so that speed is used.
#ifndef AUTOSEAL_SEALSEND_JOG_TERMINAL_H
#define AUTOSEAL_SEALSEND_JOG_TERMINAL_H

#include <functional>
#include <optional>
#include <string>
#include <string_view>

#include "job_runner.h"

namespace autoseal::sealsend {

class Machine;

// A key (or escape sequence) typed in the jog screen.
struct JogKey {
  enum class Kind { kMove, kStep, kContinuous, kStop, kQuit, kNone } kind = Kind::kNone;
  int sx = 0;  // kMove: the direction, -1, 0 or 1 per axis
  int sy = 0;
  double step_mm = 0.0;  // kStep
  char typed = 0;        // kNone: the byte typed, when it was one byte (an extension's key)
};
// Splits typed bytes into keys; an escape sequence for an arrow key is one key.
void for_each_jog_key(std::string_view typed, void (*each)(const JogKey&, void*), void* context);
JogKey jog_key_of(std::string_view sequence);

// What a program adds to the jog (sealcal teach: Enter records, u undoes, f finishes). Its keys are
// the single bytes the jog itself leaves unused (JogKey::Kind::kNone); the jog's own keys, its
// dead-man and its stop on q, on a lost link and at the end stay as they are.
struct JogExtension {
  enum class Action { kNotMine, kDone, kLeave };  // kLeave: end the jog as q does
  std::string help;  // appended to the keys line shown when the jog starts
  std::function<Action(char typed, sender::MachineSession&, sender::TimePoint)> on_key;
  // Appended to the live position line (e.g. what is asked for next); may be empty.
  std::function<std::string()> status;
  // Called once, when the session is connected and the jog's keys line has been shown.
  std::function<void(sender::MachineSession&)> on_start;
};

// Runs the interactive jog on a terminal (stdin must be one), with `extension`'s keys if given,
// and returns how the machine session ended.
MachineRun run_jog(Machine& machine, const JogExtension* extension = nullptr);
// `sealsend jog`: run_jog, then the result line and the exit code.
int run_jog_terminal(Machine& machine);

}  // namespace autoseal::sealsend

#endif  // AUTOSEAL_SEALSEND_JOG_TERMINAL_H
