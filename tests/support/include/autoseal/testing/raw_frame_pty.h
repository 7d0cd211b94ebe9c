// A raw-frame test client on sealsim's pseudo-tty, in wall-clock time: it encodes any host
// message (messages.h) into a frame, writes it, and decodes what comes back frame by frame. For
// the tests of messages the sender library does not send (the settings); jobs go through the
// real sender (pty_line.h).
#pragma once

#include <fcntl.h>
#include <poll.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdint>
#include <cstring>
#include <string>

#include "autoseal/frame.h"
#include "autoseal/messages.h"

namespace autoseal::testing {

class RawFramePty {
 public:
  explicit RawFramePty(const std::string& device) {
    fd_ = ::open(device.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK);
    if (fd_ < 0) {
      error_ = "cannot open " + device + ": " + std::strerror(errno);
      return;
    }
    termios t{};
    if (tcgetattr(fd_, &t) == 0) {
      cfmakeraw(&t);
      tcsetattr(fd_, TCSANOW, &t);
    }
  }
  ~RawFramePty() {
    if (fd_ >= 0) ::close(fd_);
  }
  RawFramePty(const RawFramePty&) = delete;
  RawFramePty& operator=(const RawFramePty&) = delete;

  bool is_open() const { return fd_ >= 0; }
  const std::string& error() const { return error_; }

  // Sends `message` with the next seq (returned); a 0x00 first, as sealsend does.
  template <typename Message>
  uint8_t send(const Message& message) {
    const uint8_t seq = ++seq_;
    uint8_t wire[1 + kMaxWireFrameSize];
    wire[0] = kFrameDelimiter;
    const size_t n = encode_message(message, seq, wire + 1, sizeof wire - 1);
    size_t done = 0;
    const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(1);
    while (n > 0 && done < n + 1 && std::chrono::steady_clock::now() < give_up) {
      const ssize_t w = ::write(fd_, wire + done, n + 1 - done);
      if (w > 0) {
        done += static_cast<size_t>(w);
      } else {
        pollfd p{fd_, POLLOUT, 0};
        ::poll(&p, 1, 10);
      }
    }
    return seq;
  }

  // Reads frames until one of type Message for which `accept(message)` holds arrives (true), or
  // `timeout` passes (false). Frames of other types are dropped.
  template <typename Message, typename Accept>
  bool wait_for(Message* out, Accept accept, std::chrono::milliseconds timeout) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < deadline) {
      uint8_t byte = 0;
      const ssize_t n = ::read(fd_, &byte, 1);
      if (n != 1) {
        pollfd p{fd_, POLLIN, 0};
        ::poll(&p, 1, 10);
        continue;
      }
      if (decoder_.push(byte) != FrameStatus::kFrame ||
          decoder_.type() != static_cast<uint8_t>(Message::kType)) {
        continue;
      }
      if (decode_message(decoder_, out) == DecodeResult::kOk && accept(*out)) return true;
    }
    return false;
  }

 private:
  int fd_ = -1;
  std::string error_;
  FrameDecoder decoder_;
  uint8_t seq_ = 0;
};

}  // namespace autoseal::testing
