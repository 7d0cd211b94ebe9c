// sealsim's pseudo-tty and the faulty bytes across it (see pty_link.h).
#include "pty_link.h"

#include <fcntl.h>
#include <poll.h>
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
  tcsetattr(slave_, TCSANOW, &t);
  fcntl(master_, F_SETFL, fcntl(master_, F_GETFL) | O_NONBLOCK);
}

Pty::~Pty() {
  if (slave_ >= 0) close(slave_);
  if (master_ >= 0) close(master_);
}

void Pty::release_slave() {
  if (slave_ >= 0) close(slave_);
  slave_ = -1;
}

bool Pty::host_closed() const {
  if (slave_ >= 0) return false;
  pollfd p{master_, POLLIN, 0};
  return poll(&p, 1, 0) > 0 && (p.revents & POLLHUP) != 0;
}

PtyLink::PtyLink(const std::string& symlink_path, const FaultRates& to_controller,
                 const FaultRates& to_host, uint64_t seed)
    : rx_faults_(to_controller, seed ^ 0x5eed0001u), tx_faults_(to_host, seed ^ 0x5eed0002u) {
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

void PtyLink::to_controller(Machine& machine, double wall_dt, bool bursts) {
  uint8_t buffer[4096];
  for (;;) {
    const ssize_t n = read(pty_.fd(), buffer, sizeof buffer);
    if (n <= 0) break;
    rx_faults_.process(buffer, static_cast<size_t>(n), inbound_);
  }
  if (bursts) rx_faults_.tick(wall_dt, inbound_);
  machine.host_write(inbound_.data(), inbound_.size());
  inbound_.clear();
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
