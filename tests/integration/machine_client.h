// A raw-frame client for sealsim's pty, for the integration tests that prepare the machine
// before a job: HOME, MOVE_TO and GET_STATUS frames encoded with common/'s messages, replies
// decoded the same way, GET_STATUS every 10 ms of wall time (which also feeds the controller's
// link watchdog). A command is resent with its seq every 100 ms until the controller ACKs or
// NAKs it, and CONNECT until a HELLO comes, so it works over sealsim's injected link faults. It clears HUPCL before it closes, as sealsend does, so the next open (the
// sender's PtyLine) does not reset the board and the homing is kept. Not a sender: jobs go
// through the real sender library.
#pragma once

#include <fcntl.h>
#include <poll.h>
#include <termios.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include "autoseal/frame.h"
#include "autoseal/messages.h"

namespace autoseal::testing {

class MachineClient {
 public:
  explicit MachineClient(const std::string& device) {
    fd_ = ::open(device.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
    if (fd_ < 0) return;
    termios t{};
    tcgetattr(fd_, &t);
    cfmakeraw(&t);
    t.c_cflag &= ~static_cast<tcflag_t>(HUPCL);
    tcsetattr(fd_, TCSANOW, &t);
  }
  ~MachineClient() {
    if (fd_ >= 0) ::close(fd_);
  }
  MachineClient(const MachineClient&) = delete;
  MachineClient& operator=(const MachineClient&) = delete;

  bool is_open() const { return fd_ >= 0; }
  const std::optional<StatusMsg>& status() const { return status_; }
  const std::optional<HelloMsg>& hello() const { return hello_; }
  const std::optional<NakMsg>& last_nak() const { return nak_; }

  template <typename Message>
  uint8_t send(const Message& m) {
    uint8_t wire[kMaxWireFrameSize + 1];
    wire[0] = 0;  // a delimiter first: whatever came before is a separate frame
    const size_t n = encode_message(m, ++seq_, wire + 1, sizeof wire - 1);
    if (n != 0) (void)!::write(fd_, wire, n + 1);
    return seq_;
  }

  // A command: sent now and again every 100 ms (the same seq: a duplicate to the controller)
  // until its ACK or NAK arrives, inside wait().
  template <typename Message>
  uint8_t command(const Message& m) {
    const uint8_t seq = send(m);
    pending_.assign(kMaxWireFrameSize + 1, 0);
    pending_.resize(encode_message(m, seq, pending_.data() + 1, pending_.size() - 1) + 1);
    pending_seq_ = seq;
    last_resend_ = std::chrono::steady_clock::now();
    return seq;
  }

  // Polls until `done(status)` holds (true) or the NAK of `seq` or `timeout` (false).
  template <typename Done>
  bool wait(Done done, std::chrono::milliseconds timeout, uint8_t seq = 0) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    auto next_poll = std::chrono::steady_clock::now();
    while (std::chrono::steady_clock::now() < deadline) {
      const auto now = std::chrono::steady_clock::now();
      if (now >= next_poll) {
        send(GetStatusMsg{});
        next_poll += std::chrono::milliseconds(10);
      }
      if (now - last_resend_ >= std::chrono::milliseconds(100)) {
        last_resend_ = now;
        if (!hello_) send(ConnectMsg{});
        if (!pending_.empty()) (void)!::write(fd_, pending_.data(), pending_.size());
      }
      pollfd p{fd_, POLLIN, 0};
      if (poll(&p, 1, 5) > 0) {
        uint8_t buf[512];
        const ssize_t n = ::read(fd_, buf, sizeof buf);
        for (ssize_t i = 0; i < n; ++i) {
          if (decoder_.push(buf[i]) != FrameStatus::kFrame) continue;
          StatusMsg s;
          HelloMsg h;
          NakMsg k;
          AckMsg a;
          if (decode_message(decoder_, &s) == DecodeResult::kOk) status_ = s;
          if (decode_message(decoder_, &h) == DecodeResult::kOk) hello_ = h;
          if (decode_message(decoder_, &a) == DecodeResult::kOk && a.acked_seq == pending_seq_) {
            pending_.clear();
          }
          if (decode_message(decoder_, &k) == DecodeResult::kOk) {
            nak_ = k;
            if (k.rejected_seq == pending_seq_ && k.reason != NakReason::kCorruptFrame) pending_.clear();
            if (seq != 0 && k.rejected_seq == seq && k.reason != NakReason::kCorruptFrame) return false;
          }
        }
      }
      if (status_ && hello_ && done(*status_)) return true;
    }
    return false;
  }

  // CONNECT, then the first STATUS: HELLO's geometry known.
  bool connect(std::chrono::milliseconds timeout) {
    send(ConnectMsg{});
    return wait([](const StatusMsg&) { return true; }, timeout);
  }

  // HOME both axes; true once IDLE and homed. The controller's link watchdog is fed meanwhile.
  bool home(std::chrono::milliseconds timeout) {
    const uint8_t seq = command(HomeMsg{kHomeX | kHomeY});
    bool left_idle = false;
    return wait(
        [&](const StatusMsg& s) {
          if (s.state != ControllerState::kIdle) left_idle = true;
          return left_idle && s.state == ControllerState::kIdle && (s.flags & kFlagHomed) != 0;
        },
        timeout, seq);
  }

  double counts_per_mm() const {
    return hello_ ? hello_->counts_per_step * 1000.0 / hello_->step_um : 0.0;
  }

  // MOVE_TO a machine position in mm; true once IDLE within 0.1 mm of it.
  bool move_to(double x_mm, double y_mm, std::chrono::milliseconds timeout) {
    const double cpm = counts_per_mm();
    const auto x = static_cast<int32_t>(std::lround(x_mm * cpm));
    const auto y = static_cast<int32_t>(std::lround(y_mm * cpm));
    const uint8_t seq = command(MoveToMsg{x, y, 0});
    return wait(
        [&](const StatusMsg& s) {
          return s.state == ControllerState::kIdle && std::abs(s.machine_x_counts - x) <= 0.1 * cpm &&
                 std::abs(s.machine_y_counts - y) <= 0.1 * cpm;
        },
        timeout, seq);
  }

 private:
  int fd_ = -1;
  uint8_t seq_ = 200;
  FrameDecoder decoder_;
  std::optional<StatusMsg> status_;
  std::optional<HelloMsg> hello_;
  std::optional<NakMsg> nak_;
  std::vector<uint8_t> pending_;  // the command's wire bytes until ACKed or NAKed
  uint8_t pending_seq_ = 0;
  std::chrono::steady_clock::time_point last_resend_{};
};

}  // namespace autoseal::testing
