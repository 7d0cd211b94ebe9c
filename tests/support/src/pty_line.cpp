// PtyLine: a StreamSession on a pseudo-tty, driven by poll(2) and the steady clock.
#include "autoseal/testing/pty_line.h"

#include <fcntl.h>
#include <poll.h>
#include <termios.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

namespace autoseal::sender::testing {

PtyLine::PtyLine(const std::string& device) : device_(device) {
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

PtyLine::~PtyLine() { close(); }

void PtyLine::close() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
}

void PtyLine::write(std::span<const uint8_t> bytes) {
  const uint8_t* data = bytes.data();
  size_t size = bytes.size();
  const auto give_up = Clock::now() + std::chrono::seconds(1);
  while (fd_ >= 0 && size > 0) {
    const ssize_t n = ::write(fd_, data, size);
    if (n > 0) {
      data += n;
      size -= static_cast<size_t>(n);
      continue;
    }
    if (n < 0 && (errno == EAGAIN || errno == EINTR) && Clock::now() < give_up) {
      pollfd p{fd_, POLLOUT, 0};
      ::poll(&p, 1, 10);
      continue;
    }
    // sealsim is gone or stopped reading: the frame is lost, as on a dead line; the session's
    // timers notice.
    if (error_.empty()) error_ = "write to " + device_ + " failed: " + std::strerror(errno);
    return;
  }
}

bool PtyLine::run(StreamSession& session, std::chrono::milliseconds timeout) {
  if (fd_ < 0) return false;
  const TimePoint start = Clock::now();
  if (session.phase() == Phase::kNotStarted) session.begin(start);
  uint8_t buffer[1024];
  while (!session.finished()) {
    TimePoint now = Clock::now();
    if (now - start >= timeout) break;
    // Sleep until bytes arrive or the session's next timer, at most 5 ms.
    const auto until_deadline = session.next_deadline() - now;
    const auto wait = std::clamp<Duration>(std::chrono::duration_cast<Duration>(until_deadline),
                                           Duration::zero(), std::chrono::milliseconds(5));
    pollfd p{fd_, POLLIN, 0};
    ::poll(&p, 1, static_cast<int>(std::chrono::ceil<std::chrono::milliseconds>(wait).count()));
    for (;;) {
      const ssize_t n = ::read(fd_, buffer, sizeof buffer);
      now = Clock::now();
      if (n > 0) {
        session.on_bytes(std::span<const uint8_t>(buffer, static_cast<size_t>(n)), now);
        continue;
      }
      if (n < 0 && (errno == EAGAIN || errno == EINTR)) break;
      const std::string why = n == 0 ? device_ + " closed" : device_ + ": " + std::strerror(errno);
      session.on_port_failed(why, now);
      break;
    }
    now = Clock::now();
    if (!session.finished() && now >= session.next_deadline()) session.service(now);
  }
  return session.finished();
}

}  // namespace autoseal::sender::testing
