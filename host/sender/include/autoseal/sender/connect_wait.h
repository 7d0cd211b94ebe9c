// The wait for the controller's HELLO after the port opened, the same for the job's handshake and
// the machine session: silence for connect_probe_after (a Mega that the open reset is in its
// bootloader), then a CONNECT every connect_probe_interval until connect_timeout. When no HELLO
// came, the bootloader question goes out once, after a quiet line as avrdude's sign-on follows its
// reset pulse, and 300 ms more are given for an answer; then the wait gives up with what answered
// instead (ForeignFirmware), or with "no controller answered".
#pragma once

#include <string>

#include "autoseal/sender/foreign_firmware.h"
#include "autoseal/sender/link.h"
#include "autoseal/sender/session_types.h"

namespace autoseal::sender {

class ConnectWait {
 public:
  static constexpr Duration kBootloaderAnswerWait = std::chrono::milliseconds(300);
  // No byte goes out for this long before the bootloader question: it waits that long after the
  // last CONNECT (sealsim --bootloader resets the board on a sign-on after 250 ms of quiet line).
  static constexpr Duration kQuietBeforeQuestion = std::chrono::milliseconds(500);

  enum class Due { kNothing, kConnect, kBootloaderQuestion, kGiveUp };

  // `probe_after`, `interval`, `timeout`: the session's connect timings.
  void begin(TimePoint now, Duration probe_after, Duration interval, Duration timeout);
  // What is due now; the caller sends it (kConnect: a CONNECT; kBootloaderQuestion: the bytes of
  // bootloader_question()) or ends the session with give_up_message() (kGiveUp).
  Due service(TimePoint now);
  // service(), with what is due sent on `link`: true when the wait gave up (give_up_message()).
  bool serve(TimePoint now, Link& link);
  TimePoint next_deadline() const;
  // Every byte that came while waiting.
  void feed(std::span<const uint8_t> bytes) { foreign_.feed(bytes); }
  std::string give_up_message() const;

 private:
  TimePoint deadline_{};
  TimePoint next_probe_{};
  Duration interval_{};
  Duration timeout_{};
  TimePoint last_sent_{};
  bool asked_bootloader_ = false;
  ForeignFirmware foreign_;
};

}  // namespace autoseal::sender
