// sealsim's link to the host: the pseudo-tty in raw mode (and the --link symlink to its slave),
// and the bytes each millisecond moves between it and the controller through the injected faults
// of each direction. It is not the controller's UART model (each Machine has its own, at the
// emulated baud) nor the fault model itself (fault_injector.h); it never waits for the host.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "autoseal/sim/fault_injector.h"
#include "autoseal/sim/machine.h"

namespace autoseal::sim {

// The pseudo-tty, raw mode, master non-blocking. The slave stays open here too, so the master
// never reads EIO while no client has it open (the sender may close and reopen the port).
class Pty {
 public:
  Pty();
  ~Pty();
  Pty(const Pty&) = delete;
  Pty& operator=(const Pty&) = delete;
  int fd() const { return master_; }
  const std::string& slave_path() const { return slave_path_; }
  // Lets go of sealsim's own slave descriptor, so that host_closed() can tell when the host has
  // closed the port too.
  void release_slave();
  // After release_slave(): no one has the slave open any more (the master sees a hang-up).
  bool host_closed() const;

 private:
  int master_ = -1;
  int slave_ = -1;
  std::string slave_path_;
};

class PtyLink {
 public:
  // `symlink_path` (may be empty): made to point at the slave before anyone is told its path.
  PtyLink(const std::string& symlink_path, const FaultRates& to_controller,
          const FaultRates& to_host, uint64_t seed);
  // Removes the symlink.
  ~PtyLink();
  PtyLink(const PtyLink&) = delete;
  PtyLink& operator=(const PtyLink&) = delete;

  const std::string& slave_path() const { return pty_.slave_path(); }
  int fd() const { return pty_.fd(); }

  // What the host wrote since the last call, through the faults, into the controller's UART.
  // `bursts`: garbage bursts may come (not once the job is finishing); `wall_dt` is the wall time
  // since the last call.
  void to_controller(Machine& machine, double wall_dt, bool bursts);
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
  std::vector<uint8_t> inbound_;
  std::vector<uint8_t> pending_out_;
};

}  // namespace autoseal::sim
