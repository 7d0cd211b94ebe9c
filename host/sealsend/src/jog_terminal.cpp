// The interactive jog (jog_terminal.h).
#include "jog_terminal.h"

#include <chrono>
#include <cstdio>
#include <string>

#include "autoseal/sender/settings_table.h"
#include "autoseal/sender/text_format.h"
#include "machine_commands.h"

namespace autoseal::sealsend {

namespace {

using sender::format;
using sender::MachineOp;

constexpr const char* kKeysHelp =
    "jog: arrows or h/j/k/l move, 1/2/3 step 0.1/1/10 mm, c continuous on/off, space stops, q leaves";

}  // namespace

JogKey jog_key_of(std::string_view s) {
  JogKey k;
  auto move = [&](int sx, int sy) {
    k.kind = JogKey::Kind::kMove;
    k.sx = sx;
    k.sy = sy;
  };
  if (s == "\x1b[A" || s == "\x1bOA" || s == "k") {
    move(0, 1);
  } else if (s == "\x1b[B" || s == "\x1bOB" || s == "j") {
    move(0, -1);
  } else if (s == "\x1b[C" || s == "\x1bOC" || s == "l") {
    move(1, 0);
  } else if (s == "\x1b[D" || s == "\x1bOD" || s == "h") {
    move(-1, 0);
  } else if (s == "1" || s == "2" || s == "3") {
    k.kind = JogKey::Kind::kStep;
    k.step_mm = s == "1" ? 0.1 : (s == "2" ? 1.0 : 10.0);
  } else if (s == "c") {
    k.kind = JogKey::Kind::kContinuous;
  } else if (s == " " || s == "s") {
    k.kind = JogKey::Kind::kStop;
  } else if (s == "q" || s == "Q") {
    k.kind = JogKey::Kind::kQuit;
  }
  return k;
}

void for_each_jog_key(std::string_view typed, void (*each)(const JogKey&, void*), void* context) {
  size_t i = 0;
  while (i < typed.size()) {
    size_t n = 1;
    if (typed[i] == '\x1b' && i + 2 < typed.size() && (typed[i + 1] == '[' || typed[i + 1] == 'O')) {
      n = 3;
    }
    JogKey key = jog_key_of(typed.substr(i, n));
    if (key.kind == JogKey::Kind::kNone && n == 1) key.typed = typed[i];
    each(key, context);
    i += n;
  }
}

MachineRun run_jog(Machine& machine, const JogExtension* extension) {
  Reporter& out = machine.reporter();
  struct Screen {
    double step_mm = 1.0;
    bool continuous = false;
    int cx = 0, cy = 0;  // the running continuous jog's direction
    bool asked = false;
    bool quit = false;
    std::chrono::steady_clock::time_point last_draw{};
  } screen;
  const uint8_t unhomed_id = sender::find_setting("jog_unhomed_mm_s")->id;

  auto speed_um_s = [&](const sender::MachineSession& session) -> uint32_t {
    const bool homed = session.last_status() && (session.last_status()->flags & kFlagHomed) != 0;
    if (homed) return 0;  // the travel speed
    return static_cast<uint32_t>(session.setting(unhomed_id).value_or(5)) * 1000u;
  };

  MachineHooks hooks;
  hooks.when_idle = [&](sender::MachineSession& session, sender::TimePoint now) {
    if (!screen.asked) {
      screen.asked = true;
      session.enqueue(MachineOp::get_setting(unhomed_id), now);
      out.info(extension && !extension->help.empty() ? std::string(kKeysHelp) + "; " + extension->help
                                                     : std::string(kKeysHelp));
      if (extension && extension->on_start) extension->on_start(session);
      return;
    }
    if (screen.quit) session.close(now);
  };
  hooks.on_keys = [&](sender::MachineSession& session, std::string_view typed, sender::TimePoint now) {
    struct Context {
      sender::MachineSession& session;
      Screen& screen;
      sender::TimePoint now;
      uint32_t speed;
      Reporter& out;
      const JogExtension* extension;
    } context{session, screen, now, speed_um_s(session), out, extension};
    for_each_jog_key(typed, [](const JogKey& key, void* raw) {
      auto& c = *static_cast<Context*>(raw);
      const auto geometry = c.session.geometry();
      if (!geometry) return;
      switch (key.kind) {
        case JogKey::Kind::kMove: {
          if (c.screen.continuous) {
            if (c.session.jogging() && key.sx == c.screen.cx && key.sy == c.screen.cy) {
              c.session.enqueue(MachineOp::jog_stop(), c.now);
              return;
            }
            if (!c.session.idle()) return;
            c.screen.cx = key.sx;
            c.screen.cy = key.sy;
            c.session.enqueue(MachineOp::jog(key.sx * 1000, key.sy * 1000, c.speed, true), c.now);
            return;
          }
          if (!c.session.idle()) return;  // one step at a time: a key while moving is dropped
          const int32_t step = *geometry->counts_of_mm(c.screen.step_mm);
          c.session.enqueue(MachineOp::jog(key.sx * step, key.sy * step, c.speed, false), c.now);
          return;
        }
        case JogKey::Kind::kStep:
          c.screen.step_mm = key.step_mm;
          c.screen.continuous = false;
          if (c.session.jogging()) c.session.enqueue(MachineOp::jog_stop(), c.now);
          return;
        case JogKey::Kind::kContinuous:
          c.screen.continuous = !c.screen.continuous;
          if (c.session.jogging()) c.session.enqueue(MachineOp::jog_stop(), c.now);
          return;
        case JogKey::Kind::kStop:
          c.session.enqueue(MachineOp::jog_stop(), c.now);
          return;
        case JogKey::Kind::kQuit:
          c.screen.quit = true;
          c.session.close(c.now);
          return;
        case JogKey::Kind::kNone:
          if (c.extension && c.extension->on_key && key.typed != 0 &&
              c.extension->on_key(key.typed, c.session, c.now) == JogExtension::Action::kLeave) {
            c.screen.quit = true;
            c.session.close(c.now);
          }
          return;
      }
    }, &context);
  };
  hooks.after_event = [&](const sender::MachineSession& session) {
    const auto now = std::chrono::steady_clock::now();
    if (now - screen.last_draw < std::chrono::milliseconds(50)) return;
    screen.last_draw = now;
    const auto& s = session.last_status();
    const auto g = session.geometry();
    if (!s || !g) return;
    const bool homed = (s->flags & kFlagHomed) != 0;
    const std::string mode = screen.continuous ? "continuous" : format("step %.1f mm", screen.step_mm);
    std::string text =
        format("X %9.3f mm  Y %9.3f mm  %-8s %s  %s", g->mm_of_counts(s->machine_x_counts),
               g->mm_of_counts(s->machine_y_counts), controller_state_name(s->state),
               homed ? "homed" : "NOT homed (slow jog only)", mode.c_str());
    if (extension && extension->status) {
      const std::string more = extension->status();
      if (!more.empty()) text += "  " + more;
    }
    if (out.options().json) {
      out.event({{"event", "position"}, {"x_mm", g->mm_of_counts(s->machine_x_counts)},
                 {"y_mm", g->mm_of_counts(s->machine_y_counts)}, {"state", controller_state_name(s->state)},
                 {"homed", homed}});
    } else {
      out.live_line(text);
    }
  };
  return machine.run(hooks, true, true);
}

int run_jog_terminal(Machine& machine) {
  const MachineRun r = run_jog(machine);
  Reporter& out = machine.reporter();
  std::string text = "jog ended";
  if (r.status && r.hello) {
    const sender::MachineGeometry g = sender::MachineGeometry::of(*r.hello);
    text = "jog ended at " + sender::mm_text({g.mm_of_counts(r.status->machine_x_counts),
                                              g.mm_of_counts(r.status->machine_y_counts)});
  }
  return finish_verb(out, "jog", r.outcome, text);
}

}  // namespace autoseal::sealsend
