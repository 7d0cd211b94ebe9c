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
  // Machine coordinates (STATUS): homed, the carriage in encoder counts from machine zero (from
  // the power-up position until homed), the inputs and outputs, the fault's detail (the switch
  // of FAULT(LIMIT), the HomingFailure of FAULT(HOMING_FAILED)) and how the last job ended.
  bool homed = false;
  int32_t machine_x_counts = 0;
  int32_t machine_y_counts = 0;
  uint8_t switches = 0;  // limit_switch_bit()s of the switches that read pressed
  uint8_t buttons = 0;   // kInputCycleStart | kInputFeedHold | kInputAbort, debounced
  bool estop = false;
  bool valve_open = false;
  bool nozzle_down = false;
  uint8_t fault_detail = 0;
  JobEnd job_end = JobEnd::kNone;
  SettingsOrigin settings_origin = SettingsOrigin::kDefaultsBlank;
  uint8_t flags = 0;  // kFlag* bits as sent
  // The machine's geometry and travel settings (HELLO; for the host core its settings in use).
  uint16_t counts_per_step = 0;
  uint16_t step_um = 0;
  uint16_t travel_x_mm = 0;
  uint16_t travel_y_mm = 0;
  // The controller's own reference-minus-encoder error, in encoder counts; only the host core
  // exposes it.
  std::optional<double> following_error_x_counts;
  std::optional<double> following_error_y_counts;
};

// A STATUS's fields into `view` (the host core's view is its status(), the image's the last
// STATUS it sent: one decoding for both).
void apply_status(const StatusMsg& status, ControllerView& view);
// Machine counts in mm: counts * step_um / counts_per_step / 1000; 0 before the geometry is known.
double machine_mm(const ControllerView& view, int32_t counts);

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
  // Injects a fault into one of the plant's switches now (sealsim's --switch-fault ...@S).
  // Throws std::runtime_error where the machine cannot (the default).
  virtual void set_switch_fault(LimitSwitch which, SwitchFault fault);

  // The controller's EEPROM (the ATmega2560's 4 KiB, 0xFF blank), where its settings live.
  virtual std::vector<uint8_t> eeprom() const = 0;
  // Before the first step(): the EEPROM holds `bytes` (4096 of them, else std::invalid_argument)
  // when the controller powers up, so it boots with the settings they hold.
  virtual void load_eeprom(const std::vector<uint8_t>& bytes) = 0;
  virtual void set_code_done(std::function<void(const core::CodeDone&)> fn) = 0;

  virtual ControllerView view() const = 0;
  virtual const Plant& plant() const = 0;
  // The valve and the nozzle lift as driven now. Default: what the controller last said
  // (STATUS flags); the host core gives its actuator outputs of the last control period.
  virtual bool valve_open() const { return view().valve_open; }
  virtual bool nozzle_down() const { return view().nozzle_down; }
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
