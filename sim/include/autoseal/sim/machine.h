// What sealsim drives: a controller on a simulated robot, either the firmware core compiled for
// the host (SimMachine) or the real sealfw.elf in simavr (AvrMachine). One small interface so
// sealsim's loop, trace, plot, stats and fault injection are one code path for both.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "autoseal/core/controller.h"
#include "autoseal/core/controller_config.h"
#include "autoseal/frame.h"
#include "autoseal/messages.h"
#include "autoseal/sim/plant.h"

namespace autoseal::sim {

// The controller as sealsim sees it. For the host core it is read from the controller itself,
// every millisecond; for the image it is what the controller last said on the wire (HELLO, ACK,
// STATUS), decoded before any injected fault, since its RAM layout is the compiler's business.
struct ControllerView {
  ControllerState state = ControllerState::kIdle;
  FaultCode fault = FaultCode::kNone;
  // Why a job stops and holds (STOPPING/HOLD): the host's PAUSE or the link watchdog. The image
  // says it in STATUS only, which it sends at every change of state.
  HoldReason hold_reason = HoldReason::kNone;
  InternalFault internal_fault = InternalFault::kNone;
  uint32_t session_id = 0;
  uint32_t done_index = 0;
  uint32_t end_index = 0;
  uint32_t underruns = 0;
  LinkCounters link = {};
  // The controller's own reference-minus-encoder error, in encoder counts; only the host core
  // exposes it.
  std::optional<double> following_error_x_counts;
  std::optional<double> following_error_y_counts;
};

// Decodes the controller-to-host byte stream into a ControllerView.
class WireMonitor {
 public:
  void feed(const uint8_t* data, size_t size);
  // A reset: any partial frame is gone, the next HELLO brings the new session.
  void reset();
  const ControllerView& view() const { return view_; }
  uint64_t frames() const { return frames_; }

 private:
  FrameDecoder decoder_;
  ControllerView view_;
  uint64_t frames_ = 0;
};

class Machine {
 public:
  virtual ~Machine() = default;
  virtual std::string description() const = 0;

  // One millisecond of simulated time.
  virtual void step() = 0;
  // A controller reset: motors off, RAM and queue lost, a new session, HELLO at boot; the carriage
  // stays where it is. `cause`: kSimulated for --reset-at-index, kExternal for the reset pin (the
  // port's DTR when the host opens it).
  virtual void reset(ResetCause cause) = 0;
  // A hung main loop that only the MCU's watchdog can end. False when the machine has no such
  // thing (the host core has no watchdog to test).
  virtual bool hang_main_loop() = 0;

  virtual void host_write(const uint8_t* data, size_t size) = 0;
  virtual std::vector<uint8_t> host_read() = 0;

  virtual void set_estop(bool asserted) = 0;

  // The controller's EEPROM (the ATmega2560's 4 KiB, 0xFF blank), where its settings live.
  virtual std::vector<uint8_t> eeprom() const = 0;
  // Before the first step(): the EEPROM holds `bytes` (4096 of them, else std::invalid_argument)
  // when the controller powers up, so it boots with the settings they hold.
  virtual void load_eeprom(const std::vector<uint8_t>& bytes) = 0;
  virtual void set_code_done(std::function<void(const core::CodeDone&)> fn) = 0;

  virtual ControllerView view() const = 0;
  virtual const Plant& plant() const = 0;
  // What the H-bridge gets now, per axis (0 = motor off).
  virtual int drive_x() const = 0;
  virtual int drive_y() const = 0;
  virtual uint64_t elapsed_ms() const = 0;
  double time_s() const { return static_cast<double>(elapsed_ms()) / 1000.0; }

  // Lines for the stats summary that only this kind of machine has (may be empty).
  virtual std::vector<std::string> extra_stats() const { return {}; }
};

// The firmware core compiled for the host, on the simulated board (SimMachine).
// `link_timeout_scale`: the controller's link watchdog stretched this many times
// (Controller::set_link_timeout_scale_q8): sealsim's --speed, so it stays link_timeout_ms of wall
// time for a sender that paces its heartbeats in real time.
std::unique_ptr<Machine> make_host_machine(const PlantParams& plant,
                                           const core::ControllerConfig& config, uint32_t baud,
                                           uint64_t seed, double link_timeout_scale = 1.0);

}  // namespace autoseal::sim
