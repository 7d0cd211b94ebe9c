// The wait for HELLO (connect_wait.h).
#include "autoseal/sender/connect_wait.h"

#include <algorithm>

#include "autoseal/sender/text_format.h"

namespace autoseal::sender {

void ConnectWait::begin(TimePoint now, Duration probe_after, Duration interval, Duration timeout) {
  deadline_ = now + timeout;
  next_probe_ = now + probe_after;
  interval_ = interval;
  timeout_ = timeout;
  last_sent_ = now;
  asked_bootloader_ = false;
  foreign_ = ForeignFirmware{};
}

ConnectWait::Due ConnectWait::service(TimePoint now) {
  if (now >= deadline_) {
    if (asked_bootloader_ || !foreign_.found().empty()) return Due::kGiveUp;
    if (now < last_sent_ + kQuietBeforeQuestion) {  // the line goes quiet first
      deadline_ = last_sent_ + kQuietBeforeQuestion;
      next_probe_ = TimePoint::max();
      return Due::kNothing;
    }
    asked_bootloader_ = true;
    last_sent_ = now;
    deadline_ = now + kBootloaderAnswerWait;
    next_probe_ = TimePoint::max();
    return Due::kBootloaderQuestion;
  }
  if (now >= next_probe_) {
    next_probe_ = now + interval_;
    last_sent_ = now;
    return Due::kConnect;
  }
  return Due::kNothing;
}

bool ConnectWait::serve(TimePoint now, Link& link) {
  switch (service(now)) {
    case Due::kGiveUp: return true;
    case Due::kConnect: link.send(ConnectMsg{}, now); break;
    case Due::kBootloaderQuestion: link.write_raw(bootloader_question(), now); break;
    case Due::kNothing: break;
  }
  return false;
}

TimePoint ConnectWait::next_deadline() const { return std::min(deadline_, next_probe_); }

std::string ConnectWait::give_up_message() const {
  return no_controller_message(seconds_of(timeout_), foreign_.found());
}

}  // namespace autoseal::sender
