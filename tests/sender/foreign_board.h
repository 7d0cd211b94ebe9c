// A test fixture: a pseudo-tty that plays a board without the autoseal firmware, for sealsend to
// connect to. It answers what sealsend sends: GRBL's banner at the first bytes (as a GRBL board
// that a reset started prints it), or, for an STK500v2 sign-on, the Mega bootloader's reply
// ("AVRISP_2"). Canned bytes, not a model of either program; the real bootloader runs in
// tests/hil/flash_hil_test.cpp.
#pragma once

#include <fcntl.h>
#include <poll.h>
#include <stdlib.h>
#include <unistd.h>

#include <atomic>
#include <string>
#include <thread>
#include <vector>

namespace autoseal::sender::testing {

class ForeignBoard {
 public:
  enum class Plays { kGrbl, kStk500v2Bootloader };

  explicit ForeignBoard(Plays plays) : plays_(plays) {
    master_ = ::posix_openpt(O_RDWR | O_NOCTTY);
    if (master_ < 0 || ::grantpt(master_) != 0 || ::unlockpt(master_) != 0) return;
    slave_ = ::ptsname(master_);
    thread_ = std::thread([this] { serve(); });
  }
  ~ForeignBoard() {
    stop_ = true;
    if (thread_.joinable()) thread_.join();
    if (master_ >= 0) ::close(master_);
  }
  ForeignBoard(const ForeignBoard&) = delete;
  ForeignBoard& operator=(const ForeignBoard&) = delete;

  const std::string& port() const { return slave_; }
  bool answered() const { return answered_; }

 private:
  void serve() {
    std::vector<uint8_t> seen;
    while (!stop_) {
      pollfd p{master_, POLLIN, 0};
      if (::poll(&p, 1, 20) <= 0 || (p.revents & POLLIN) == 0) continue;
      uint8_t buf[256];
      const ssize_t n = ::read(master_, buf, sizeof buf);
      if (n <= 0) continue;
      seen.insert(seen.end(), buf, buf + n);
      if (plays_ == Plays::kGrbl && !answered_) {
        reply("\r\nGrbl 1.1h ['$' for help]\r\n");
      } else if (plays_ == Plays::kStk500v2Bootloader && has_sign_on(seen)) {
        seen.clear();
        std::string m = {'\x1B', '\x01', '\x00', '\x0B', '\x0E', '\x01', '\x00', '\x08'};
        m += "AVRISP_2";
        char x = 0;
        for (char c : m) x = static_cast<char>(x ^ c);
        reply(m + x);
      }
    }
  }
  static bool has_sign_on(const std::vector<uint8_t>& b) {
    for (size_t i = 0; i + 7 <= b.size(); ++i) {
      if (b[i] == 0x1B && b[i + 2] == 0 && b[i + 3] == 1 && b[i + 4] == 0x0E && b[i + 5] == 0x01) return true;
    }
    return false;
  }
  void reply(const std::string& bytes) {
    if (::write(master_, bytes.data(), bytes.size()) == static_cast<ssize_t>(bytes.size())) answered_ = true;
  }

  Plays plays_;
  int master_ = -1;
  std::string slave_;
  std::thread thread_;
  std::atomic<bool> stop_{false};
  std::atomic<bool> answered_{false};
};

}  // namespace autoseal::sender::testing
