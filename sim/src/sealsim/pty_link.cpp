// sealsim's pseudo-tty, the faulty bytes across it and the board's reset on open (see pty_link.h).
#include "pty_link.h"

#include <fcntl.h>
#include <poll.h>
#include <sys/inotify.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <stdexcept>

namespace autoseal::sim {

Pty::Pty() {
  master_ = posix_openpt(O_RDWR | O_NOCTTY);
  if (master_ < 0 || grantpt(master_) != 0 || unlockpt(master_) != 0) {
    throw std::runtime_error(std::string("cannot open a pseudo-tty: ") + std::strerror(errno));
  }
  const char* name = ptsname(master_);
  if (name == nullptr) throw std::runtime_error("ptsname failed");
  slave_path_ = name;
  slave_ = open(name, O_RDWR | O_NOCTTY);
  if (slave_ < 0) throw std::runtime_error("cannot open " + slave_path_);
  termios t{};
  tcgetattr(slave_, &t);
  cfmakeraw(&t);
  t.c_cflag |= HUPCL;
  tcsetattr(slave_, TCSANOW, &t);
  fcntl(master_, F_SETFL, fcntl(master_, F_GETFL) | O_NONBLOCK);
  watch_ = inotify_init1(IN_NONBLOCK | IN_CLOEXEC);
  if (watch_ < 0 || inotify_add_watch(watch_, name, IN_OPEN | IN_CLOSE) < 0) {
    throw std::runtime_error("cannot watch " + slave_path_ + " for the host's opens (inotify): " +
                             std::strerror(errno) + "; --no-reset-on-open runs without them");
  }
}

Pty::~Pty() {
  if (watch_ >= 0) close(watch_);
  if (slave_ >= 0) close(slave_);
  if (master_ >= 0) close(master_);
}

void Pty::release_slave() {
  // Our own close would look like the host's.
  if (watch_ >= 0) close(watch_);
  watch_ = -1;
  if (slave_ >= 0) close(slave_);
  slave_ = -1;
}

std::vector<Pty::HostUse> Pty::host_uses() {
  std::vector<HostUse> uses;
  if (watch_ < 0) return uses;
  alignas(inotify_event) char buffer[4096];
  for (;;) {
    const ssize_t n = read(watch_, buffer, sizeof buffer);
    if (n <= 0) break;
    for (ssize_t at = 0; at < n;) {
      const auto* event = reinterpret_cast<const inotify_event*>(buffer + at);
      if (event->mask & IN_OPEN) uses.push_back(HostUse::kOpened);
      if (event->mask & IN_CLOSE) uses.push_back(HostUse::kClosed);
      at += static_cast<ssize_t>(sizeof(inotify_event) + event->len);
    }
  }
  return uses;
}

bool Pty::hangs_up_on_close() const {
  termios t{};
  return slave_ >= 0 && tcgetattr(slave_, &t) == 0 && (t.c_cflag & HUPCL) != 0;
}

bool Pty::host_closed() const {
  if (slave_ >= 0) return false;
  pollfd p{master_, POLLIN, 0};
  return poll(&p, 1, 0) > 0 && (p.revents & POLLHUP) != 0;
}

bool AutoReset::resets_now(Pty& pty) {
  bool reset = false;
  for (const Pty::HostUse use : pty.host_uses()) {
    if (use == Pty::HostUse::kOpened) {
      if (open_count_++ != 0) continue;  // DTR is asserted already
      ++opens_;
      if (!first_open_ && !dtr_held_ && modelled_) reset = true;
      first_open_ = false;
    } else if (open_count_ > 0 && --open_count_ == 0) {
      // Read when the close is seen, at the next simulated millisecond (with --firmware, as long as
      // simavr takes for one): a host that opens the port sooner and changes HUPCL at once hides
      // the closer's setting. Programs started one after the other are far slower than that.
      dtr_held_ = !pty.hangs_up_on_close();
    }
  }
  if (reset) ++resets_;
  return reset;
}

PtyLink::PtyLink(const std::string& symlink_path, const FaultRates& to_controller,
                 const FaultRates& to_host, uint64_t seed, bool reset_on_open,
                 bool reset_on_sign_on)
    : rx_faults_(to_controller, seed ^ 0x5eed0001u),
      tx_faults_(to_host, seed ^ 0x5eed0002u),
      auto_reset_(reset_on_open),
      sign_on_(reset_on_sign_on) {
  if (!symlink_path.empty()) {
    std::remove(symlink_path.c_str());
    if (symlink(pty_.slave_path().c_str(), symlink_path.c_str()) != 0) {
      throw std::runtime_error("cannot create link " + symlink_path + ": " + std::strerror(errno));
    }
    symlink_path_ = symlink_path;
  }
}

PtyLink::~PtyLink() { remove_symlink(); }

void PtyLink::remove_symlink() {
  if (!symlink_path_.empty()) unlink(symlink_path_.c_str());
  symlink_path_.clear();
}

bool PtyLink::to_controller(Machine& machine, double wall_dt, bool bursts) {
  uint8_t buffer[4096];
  for (;;) {
    const ssize_t n = read(pty_.fd(), buffer, sizeof buffer);
    if (n <= 0) break;
    rx_faults_.process(buffer, static_cast<size_t>(n), inbound_);
  }
  if (bursts) rx_faults_.tick(wall_dt, inbound_);
  bool reset = false;
  const std::vector<uint8_t> bytes = sign_on_.filter(inbound_, wall_dt, &reset);
  if (reset) machine.reset(ResetCause::kExternal);
  machine.host_write(bytes.data(), bytes.size());
  inbound_.clear();
  return reset;
}

void PtyLink::to_host(Machine& machine, double wall_dt, bool bursts) {
  const std::vector<uint8_t> bytes = machine.host_read();
  tx_faults_.process(bytes.data(), bytes.size(), pending_out_);
  if (bursts) tx_faults_.tick(wall_dt, pending_out_);
  while (!pending_out_.empty()) {
    const ssize_t n = write(pty_.fd(), pending_out_.data(), pending_out_.size());
    if (n <= 0) break;
    pending_out_.erase(pending_out_.begin(), pending_out_.begin() + n);
  }
  if (pending_out_.size() > (1u << 16)) pending_out_.clear();  // nobody reads: the line overruns
}

}  // namespace autoseal::sim
