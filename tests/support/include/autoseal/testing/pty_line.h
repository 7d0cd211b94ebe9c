// The serial line between the real sender (sender::StreamSession) and a sealsim process, over
// sealsim's pseudo-tty in wall-clock time: the session writes through it, and run() feeds the
// session what the pty delivers, with steady_clock time, in a poll loop. What sealsend does with
// Boost.Asio, for the tests that check sealsim itself; not a second sender and not sealsend.
#pragma once

#include <chrono>
#include <cstdint>
#include <span>
#include <string>

#include "autoseal/sender/session.h"

namespace autoseal::sender::testing {

class PtyLine : public LinkWriter {
 public:
  // Opens the device raw and non-blocking; is_open() and error() tell whether it worked.
  explicit PtyLine(const std::string& device);
  ~PtyLine() override;
  PtyLine(const PtyLine&) = delete;
  PtyLine& operator=(const PtyLine&) = delete;

  bool is_open() const { return fd_ >= 0; }
  // Why the device could not be opened, or the first write that failed ("" if none).
  const std::string& error() const { return error_; }

  // LinkWriter: the whole frame, waiting for room in the pty at most a second.
  void write(std::span<const uint8_t> bytes) override;

  // Runs the session until it finishes or `timeout` of wall time passes; true if it finished.
  // A read error (sealsim gone) goes to the session as a port failure.
  bool run(StreamSession& session, std::chrono::milliseconds timeout);

  // Closes the device, so sealsim sees the host hang up.
  void close();

 private:
  int fd_ = -1;
  std::string device_;
  std::string error_;
};

}  // namespace autoseal::sender::testing
