// sealsim's link to the host: the pseudo-tty in raw mode (and the --link symlink to its slave),
// the bytes each millisecond moves between it and the controller through the injected faults
// of each direction, and the board's reset when the host opens the port (the Mega's DTR
// auto-reset). It is not the controller's UART model (each Machine has its own, at the emulated
// baud) nor the fault model itself (fault_injector.h); it never waits for the host.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "autoseal/sim/fault_injector.h"
#include "autoseal/sim/machine.h"
#include "sign_on_reset.h"

namespace autoseal::sim {

// The pseudo-tty, raw mode, master non-blocking. The slave stays open here too, so the master
// never reads EIO while no client has it open (the sender may close and reopen the port). The
// slave's termios start with HUPCL set, as a USB serial port's do (a pty's own default lacks it).
class Pty {
 public:
  Pty();
  ~Pty();
  Pty(const Pty&) = delete;
  Pty& operator=(const Pty&) = delete;
  int fd() const { return master_; }
  const std::string& slave_path() const { return slave_path_; }
  // Lets go of sealsim's own slave descriptor, so that host_closed() can tell when the host has
  // closed the port too; host_uses() reports nothing after it.
  void release_slave();
  // After release_slave(): no one has the slave open any more (the master sees a hang-up).
  bool host_closed() const;

  enum class HostUse { kOpened, kClosed };
  // The host's opens and closes of the slave since the last call, oldest first: inotify's IN_OPEN
  // and IN_CLOSE on the slave's device node, whatever path the host opened (the --link symlink
  // too). sealsim's own descriptor predates the watch and is not among them; a pty's master never
  // sees the slave's opens, hence the watch.
  std::vector<HostUse> host_uses();
  // HUPCL in the slave's termios now: the last one to set them asked for a hang-up on close.
  bool hangs_up_on_close() const;

 private:
  int master_ = -1;
  int slave_ = -1;
  int watch_ = -1;  // the inotify descriptor watching the slave
  std::string slave_path_;
};

// The Mega's auto-reset, as the host sees it: DTR reaches RESET through a capacitor, so the board
// resets when DTR is asserted again after it fell. Opening the port asserts DTR; closing it drops
// DTR only when the termios have HUPCL set (the default: sealsend clears it). So an open resets
// the board unless the last one to close the port left HUPCL cleared, and a second open while the
// port is open changes nothing. sealsim's start is the board's power-up and its first open in one:
// the controller has just booted, and that first open does not boot it again.
class AutoReset {
 public:
  explicit AutoReset(bool modelled) : modelled_(modelled) {}
  // Once per loop, before the host's bytes go to the controller: true when the host opened the
  // port and the board resets now.
  bool resets_now(Pty& pty);
  uint32_t opens() const { return opens_; }
  uint32_t resets() const { return resets_; }
  bool modelled() const { return modelled_; }

 private:
  bool modelled_;
  uint32_t open_count_ = 0;  // the host's descriptors on the slave
  bool first_open_ = true;   // no open yet since sealsim started (the power-up)
  bool dtr_held_ = false;    // the last close left DTR asserted (HUPCL cleared)
  uint32_t opens_ = 0;
  uint32_t resets_ = 0;
};

class PtyLink {
 public:
  // `symlink_path` (may be empty): made to point at the slave before anyone is told its path.
  // `reset_on_open`: model the board's auto-reset (AutoReset) or not (--no-reset-on-open).
  // `reset_on_sign_on`: a bootloader's board, reset by avrdude's sign-on (SignOnReset).
  PtyLink(const std::string& symlink_path, const FaultRates& to_controller,
          const FaultRates& to_host, uint64_t seed, bool reset_on_open, bool reset_on_sign_on);
  // Removes the symlink.
  ~PtyLink();
  PtyLink(const PtyLink&) = delete;
  PtyLink& operator=(const PtyLink&) = delete;

  const std::string& slave_path() const { return pty_.slave_path(); }
  int fd() const { return pty_.fd(); }

  // Once per loop, before to_controller(): true when the host opened the port and the board
  // resets now (the caller resets the machine, ResetCause::kExternal).
  bool reset_on_open() { return auto_reset_.resets_now(pty_); }
  const AutoReset& auto_reset() const { return auto_reset_; }

  // What the host wrote since the last call, through the faults, into the controller's UART.
  // `bursts`: garbage bursts may come (not once the job is finishing); `wall_dt` is the wall time
  // since the last call. True when an STK500v2 sign-on reset the machine first (SignOnReset).
  bool to_controller(Machine& machine, double wall_dt, bool bursts);
  const SignOnReset& sign_on_reset() const { return sign_on_; }
  // What the controller sent, through the faults, to the host; what the host does not read is
  // kept up to 64 KiB and then thrown away (a line that nobody reads overruns).
  void to_host(Machine& machine, double wall_dt, bool bursts);

  // After the job (--exit-after-job): let go of the slave and watch for the host's hang-up.
  void release_slave() { pty_.release_slave(); }
  bool host_closed() const { return pty_.host_closed(); }
  void remove_symlink();

  const FaultCounts& injected_to_controller() const { return rx_faults_.counts(); }
  const FaultCounts& injected_to_host() const { return tx_faults_.counts(); }

 private:
  std::string symlink_path_;
  FaultInjector rx_faults_;  // host -> controller
  FaultInjector tx_faults_;  // controller -> host
  Pty pty_;
  AutoReset auto_reset_;
  SignOnReset sign_on_;
  std::vector<uint8_t> inbound_;
  std::vector<uint8_t> pending_out_;
};

}  // namespace autoseal::sim
