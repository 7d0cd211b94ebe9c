// A SessionObserver for tests: keeps every notice, the outcome and the type of every frame sent.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "autoseal/sender/session.h"

namespace autoseal::sender::testing {

class RecordingObserver : public SessionObserver {
 public:
  void on_notice(Severity, const char* kind, const std::string& text) override {
    notices.push_back(std::string(kind) + ": " + text);
  }
  void on_finished(const Outcome& o) override { finished.push_back(o); }
  void on_frame_sent(uint8_t type, uint8_t, std::span<const uint8_t>) override {
    sent_types.push_back(type);
  }
  bool saw_notice(const std::string& kind) const {
    for (const auto& n : notices) {
      if (n.rfind(kind + ":", 0) == 0) return true;
    }
    return false;
  }
  std::vector<std::string> notices;
  std::vector<Outcome> finished;
  std::vector<uint8_t> sent_types;
};

}  // namespace autoseal::sender::testing
