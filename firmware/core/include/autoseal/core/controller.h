// The controller: protocol endpoint, job state machine, code queue, motion and safety, for one
// robot. Portable: no I/O of its own; a board feeds it through board.h. Both entry points run in
// the main loop, never in an interrupt: control_tick() at the fixed control rate, service() as
// often as the loop comes round (it drains the RX ring, answers frames and fills the TX ring).
// One class (one object in the AVR's RAM, calls the compiler can inline), its parts in one file
// per concern: controller_endpoint.cpp (protocol), controller_states.cpp (job states, boot),
// controller_safety.cpp (the control tick, its limits, the hard limits and the operator buttons),
// code_completion.cpp, controller_moves.cpp (MOVE_TO, JOG and the travel moves' tick),
// controller_homing.cpp (HOME), controller_settings.cpp (the settings messages and EEPROM).
// The helpers several parts call are noinline: with LTO the AVR would otherwise carry a copy of
// their 32-bit loads, stores and compares in every caller (the image's flash budget is 24 KiB).
#ifndef AUTOSEAL_CORE_CONTROLLER_H
#define AUTOSEAL_CORE_CONTROLLER_H

#include <stdint.h>

#include "autoseal/core/board.h"
#include "autoseal/core/code_queue.h"
#include "autoseal/core/controller_config.h"
#include "autoseal/core/motion.h"
#include "autoseal/core/travel_move.h"
#include "autoseal/frame.h"
#include "autoseal/messages.h"

namespace autoseal {
namespace core {

// The firmware's version, reported in HELLO: firmware/core/CMakeLists.txt's
// AUTOSEAL_FIRMWARE_VERSION, range-checked there.
#if !defined(AUTOSEAL_FIRMWARE_MAJOR) || !defined(AUTOSEAL_FIRMWARE_MINOR) || !defined(AUTOSEAL_FIRMWARE_PATCH)
#error "AUTOSEAL_FIRMWARE_MAJOR/MINOR/PATCH come from firmware/core/CMakeLists.txt"
#endif
constexpr uint8_t kFirmwareMajor = AUTOSEAL_FIRMWARE_MAJOR;
constexpr uint8_t kFirmwareMinor = AUTOSEAL_FIRMWARE_MINOR;
constexpr uint8_t kFirmwarePatch = AUTOSEAL_FIRMWARE_PATCH;

// One executed code, as the simulator's trace records it. Machine coordinates.
struct CodeDone {
  uint32_t index;
  DirectionCode code;
  LatticePoint target;     // lattice point after this code, in steps from machine zero
  int32_t measured_x;      // carriage position when the code completed, counts from machine zero
  int32_t measured_y;
  uint32_t tick;           // control ticks since boot
};
using CodeDoneObserver = void (*)(void* context, const CodeDone& done);

// What a reset that keeps RAM (watchdog, reset pin, an injected reset) carries into the next
// boot: the session and how far its codes had run, reported in HELLO so the host knows exactly
// where a job stopped. The board keeps it where the C runtime does not clear it (.noinit on the
// AVR); `check` tells it from power-on garbage.
struct ResetCarry {
  uint32_t session_id;
  uint32_t done_index;
  uint32_t check;
};

// The machine settings in the units the core computes with (counts, Q8 counts per tick),
// derived once when a setting changes (a division costs ~600 AVR cycles), never per tick.
struct MachineUnits {
  int32_t travel_x_counts;  // soft limits [0, travel] from machine zero
  int32_t travel_y_counts;
  int32_t travel_x_steps;   // the last lattice point inside: floor(travel counts / counts_per_step)
  int32_t travel_y_steps;
  int32_t travel_speed_q8;  // speeds in Q8 counts per tick, at most the servo's velocity clamp
  int32_t jog_unhomed_q8;
  int32_t homing_seek_q8;
  int32_t homing_feed_q8;
  int32_t homing_backoff_counts;
  int32_t homing_pulloff_counts;
  int32_t homing_margin_counts;
  uint32_t um_s_to_q8_q16;  // a wire speed in um/s times this, >> 16: Q8 counts per tick
  uint32_t um_s_saturating;  // wire speeds from here on give the velocity clamp or more
  bool moves_fit;  // the travel within TravelMove's reach: any MOVE_TO inside it can be made
};

// Unit conversions in 32 bits (avr-gcc's 64-bit division alone is ~1 KiB of flash), exact for
// every setting in range: um <= 2e6, counts_per_rev and lead_um <= 65535.
// noinline: one copy when derive_config() computes them at run time.
__attribute__((noinline)) constexpr int32_t um_to_counts(const ControllerConfig& c, uint32_t um) {
  return static_cast<int32_t>((um / c.lead_um) * c.counts_per_rev +
                              (um % c.lead_um) * c.counts_per_rev / c.lead_um);
}
__attribute__((noinline)) constexpr int32_t mm_s_to_q8(const ControllerConfig& c, uint32_t mm_s) {
  // 1 mm/s = 1 um per tick: um * counts_per_rev / lead_um counts per tick, Q8 (below 2^31 for
  // mm_s <= 100), at most the servo's velocity clamp.
  return mm_s * c.counts_per_rev * 256u / c.lead_um >
                 static_cast<uint32_t>(ControllerParamRange::cruise_speed_q8_max)
             ? ControllerParamRange::cruise_speed_q8_max
             : static_cast<int32_t>(mm_s * c.counts_per_rev * 256u / c.lead_um);
}
// Q8 counts per tick of 1 um/s, in Q16: counts_per_rev / lead_um * 2^24 / 1000 (2^24 / 1000 =
// 16777.2), at most 2^30.
constexpr uint32_t um_s_to_q8_q16(const ControllerConfig& c) {
  return static_cast<uint32_t>(c.counts_per_rev) * 16777u / c.lead_um;
}
// The machine units are derived in steps of at most three divisions (~2000 AVR cycles), so that
// a settings change never makes a long main-loop pass: Controller::service() derives one step a
// call. `u` is filled in place (no temporary the size of the struct to copy on the AVR).
constexpr uint8_t kMachineUnitsSteps = 9;
__attribute__((noinline)) constexpr void derive_machine_units_step(const ControllerConfig& c, MachineUnits* u, uint8_t step) {
  if (step == 0) {
    u->travel_x_counts = um_to_counts(c, static_cast<uint32_t>(c.travel_x_mm) * 1000u);
  } else if (step == 1) {
    u->travel_y_counts = um_to_counts(c, static_cast<uint32_t>(c.travel_y_mm) * 1000u);
  } else if (step == 2) {  // after the travel in counts
    const int32_t counts_per_step = static_cast<int32_t>(c.counts_per_step());
    u->travel_x_steps = u->travel_x_counts / counts_per_step;
    u->travel_y_steps = u->travel_y_counts / counts_per_step;
    u->moves_fit = u->travel_x_counts <= TravelMove::kMaxLengthCounts / 2 &&
                   u->travel_y_counts <= TravelMove::kMaxLengthCounts / 2;
  } else if (step == 3) {
    u->travel_speed_q8 = mm_s_to_q8(c, c.travel_speed_mm_s);
    u->jog_unhomed_q8 = mm_s_to_q8(c, c.jog_unhomed_mm_s);
  } else if (step == 4) {
    u->homing_seek_q8 = mm_s_to_q8(c, c.homing_seek_mm_s);
    u->homing_feed_q8 = mm_s_to_q8(c, c.homing_feed_mm_s);
  } else if (step == 5) {
    u->homing_backoff_counts = um_to_counts(c, c.homing_backoff_um);
  } else if (step == 6) {
    u->homing_pulloff_counts = um_to_counts(c, c.homing_pulloff_um);
  } else if (step == 7) {
    u->homing_margin_counts = um_to_counts(c, static_cast<uint32_t>(c.homing_margin_mm) * 1000u);
  } else {
    u->um_s_to_q8_q16 = um_s_to_q8_q16(c);
    // A wire speed at or above this is the velocity clamp: the product below stays in 32 bits.
    u->um_s_saturating = (uint32_t{1} << 30) / u->um_s_to_q8_q16;
  }
}
constexpr void derive_machine_units(const ControllerConfig& c, MachineUnits* u) {
  for (uint8_t step = 0; step < kMachineUnitsSteps; ++step) derive_machine_units_step(c, u, step);
}
constexpr MachineUnits machine_units(const ControllerConfig& c) {
  MachineUnits u = {};
  derive_machine_units(c, &u);
  return u;
}

// The controller's state that a reset clears, every field's reset value zero, so that boot()
// clears it in one loop (a store per field is ~600 bytes of the AVR image). The AVR reaches the
// first 64 bytes from the controller's `this` without pointer arithmetic: the order is the one
// that gave the smallest image. What a reset keeps
// is the Controller's own: the settings and their caches, the reset carry, the observer.
struct ResetState {
  // Safety.
  uint32_t last_rx_tick_ = 0;
  uint16_t stall_ticks_x_ = 0;
  uint16_t stall_ticks_y_ = 0;
  int32_t stall_counts_x_ = 0;
  int32_t stall_counts_y_ = 0;
  int16_t drive_x_ = 0;
  int16_t drive_y_ = 0;

  ControllerState state_ = ControllerState::kIdle;
  FaultCode fault_ = FaultCode::kNone;
  InternalFault internal_fault_ = InternalFault::kNone;
  HoldReason hold_reason_ = HoldReason::kNone;
  uint32_t tick_ = 0;
  SensorSample sample_ = {0, 0, false, 0, 0, 0, 0, 0};

  // Outputs and inputs.
  bool nozzle_down_ = false;
  uint32_t nozzle_tick_ = 0;     // when the nozzle output last changed
  bool valve_open_ = false;
  uint8_t limit_guard_ = 0;      // pressed switches a motion started away from (not armed)
  uint8_t fault_detail_ = 0;
  uint8_t buttons_ = 0;          // debounced
  uint8_t buttons_raw_ = 0;
  uint32_t buttons_change_tick_ = 0;

  // Machine coordinates.
  uint8_t homed_axes_ = 0;  // kHomeX | kHomeY
  int32_t zero_x_ = 0;      // encoder counts at machine zero
  int32_t zero_y_ = 0;

  // Job.
  uint32_t end_index_ = 0;
  uint32_t first_index_ = 0;
  int32_t origin_x_ = 0;
  int32_t origin_y_ = 0;
  LatticePoint done_position_ = {0, 0};
  uint16_t underruns_ = 0;
  bool in_underrun_ = false;

  LatticePoint job_start_ = {0, 0};  // the job's start, steps from machine zero
  JobEnd job_end_ = JobEnd::kNone;
  // The job's soft limit: codes below limit_checked_index_ end inside the travel, and
  // limit_checked_point_ is where they end; Controller::soft_limit_index_ is the first that
  // leaves it.
  uint32_t limit_checked_index_ = 0;
  LatticePoint limit_checked_point_ = {0, 0};

  // Travel moves (HOMING, MOVING, JOGGING).
  TravelMove travel_;
  bool travel_stop_ = false;       // braking to rest; the move ends there
  bool travel_link_lost_ = false;  // that brake is for the link watchdog: IDLE at rest
  uint16_t arrived_ticks_ = 0;     // since the reference came to rest: the carriage's settling
  // The jog: continuous, its last refresh, and the JOG that waits for the brake to finish.
  bool jog_continuous_ = false;
  uint32_t jog_refresh_tick_ = 0;
  JogMsg jog_ = {0, 0, 0, 0};
  bool jog_pending_ = false;
  JogMsg jog_next_ = {0, 0, 0, 0};
  // Homing.
  uint8_t homing_axes_ = 0;   // still to home (the current one included)
  uint8_t homing_axis_ = 0;   // 0: X, 1: Y
  uint8_t homing_phase_ = 0;
  uint8_t homing_released_ticks_ = 0;
  int32_t homing_zero_ = 0;   // the axis's machine zero once the slow approach tripped

  // Protocol.
  uint8_t tx_seq_ = 0;
  uint8_t last_command_type_ = 0;  // 0: none executed since boot
  uint8_t last_command_seq_ = 0;
  uint32_t last_corrupt_nak_tick_ = 0;
  bool corrupt_nak_sent_ = false;
  bool ack_pending_ = false;  // a CODES frame was queued; its ACK goes out next pass
  uint8_t ack_pending_seq_ = 0;
  bool frame_pending_ = false;  // the decoder holds a finished frame, handled next pass
  FrameStatus frame_status_ = FrameStatus::kPending;
  bool status_pending_ = false;
  bool status_built_ = false;  // status_snapshot_ holds a STATUS, sent next pass
  LinkCounters link_ = {};

  // The axis servos (their methods take their own `this`): after the fields the controller's
  // code reaches directly, so that more of those lie within short displacements (AVR).
  AxisServo servo_x_;
  AxisServo servo_y_;
};

// The controller's buffers: the code queue's codes, the frame decoder's frame and the STATUS
// snapshot. Apart from the controller, so that one initialized at compile time (the AVR image's,
// whose initial image is stored in flash as .data) does not carry their ~450 zero bytes: the
// board keeps this zero-initialized (.bss). It must outlive the controller; one per controller.
struct ControllerStorage {
  CodeQueueStorage queue;
  FrameBuffer frame;
  StatusMsg status;
};

// The controller's state that a reset keeps or that boot() sets itself: its links to the serial
// rings and its buffers, the settings and their caches, the reset carry, the observer. Built by
// the controller's constructor, or at compile time on its own: the AVR keeps that image in flash
// and copies it into a controller left all zero (.bss) at start-up, so that its ResetState
// carries no initial image; its carry_ points into the image, so that board sets its own
// (Controller::use_reset_carry). Members for the Controller only (protected).
class ControllerHead {
 public:
  // `config` is the image's defaults: what the settings are when the EEPROM holds none.
  // constexpr so that the head is computed at compile time, the machine units included.
  constexpr ControllerHead(SerialRx& rx, SerialTx& tx, ControllerStorage& storage,
                           const ControllerConfig& config)
      : rx_(rx),
        tx_(tx),
        config_(config),
        decoder_(storage.frame),
        queue_(storage.queue),
        status_snapshot_(storage.status) {
    derive_config();
  }

  // The settings image in the EEPROM (from kSettingsEepromAddress; the bytes below are the
  // board's, e.g. the Mega's boot counter): what load_settings() reads at boot and a
  // SAVE_SETTINGS writes, a byte at a time (settings_byte_due). Layout: 'A' 'S',
  // AUTOSEAL_SETTINGS_LAYOUT_VERSION, the count, each setting as int32 little-endian in the
  // list's order, then the CRC-16 (crc16.h) of all the bytes before it, little-endian.
  static constexpr uint16_t kSettingsEepromAddress = 16;
  static constexpr uint16_t kSettingsHeaderSize = 4;
  static constexpr uint16_t kSettingsImageSize =
      kSettingsHeaderSize + 4 * static_cast<uint16_t>(kSettingsCount) + 2;
  static constexpr uint8_t kSettingsMagic0 = 'A';
  static constexpr uint8_t kSettingsMagic1 = 'S';

 protected:
  // Every cache computed from config_ (counts and ticks from the settings' units), here only, so
  // the constructor and every settings change (load_settings, SET_SETTING) agree. A division
  // costs ~600 AVR cycles: never per tick. Times in ms are ticks as they are (kControlPeriodUs
  // is 1000, static_asserted in controller_config.h).
  constexpr void derive_config() {
    derive_ticks();
    derive_machine_units(config_, &units_);
    units_step_ = kMachineUnitsSteps;
  }
  // The caches but the machine units: a division or two.
  __attribute__((noinline)) constexpr void derive_ticks() {
    counts_per_step_ = config_.counts_per_step();
    link_timeout_ticks_ = config_.link_timeout_ms;
    if (link_timeout_scale_q8_ != 256) {
      link_timeout_ticks_ = link_timeout_ticks_ * link_timeout_scale_q8_ / 256u;
    }
  }

  SerialRx& rx_;
  SerialTx& tx_;
  ControllerConfig config_;
  // Caches of config_ (derive_config()).
  uint16_t counts_per_step_ = 0;
  // The link timeout in control ticks, stretched by the scale below (the config's other times
  // in ms are ticks as they are).
  uint32_t link_timeout_ticks_ = 0;
  uint16_t link_timeout_scale_q8_ = 256;  // set_link_timeout_scale_q8
  MachineUnits units_ = {};
  // A SET_SETTING's machine units: the next step to derive (kMachineUnitsSteps: none pending).
  // service() derives them before it handles another frame, so no command sees them half done.
  uint8_t units_step_ = kMachineUnitsSteps;

  FrameDecoderCore decoder_;
  CodeQueue queue_;
  StatusMsg& status_snapshot_;  // ResetState's status_built_
  PathReference reference_;
  CodeDoneObserver observer_ = nullptr;
  void* observer_context_ = nullptr;
  // What boot() sets to other values than ResetState's zeros.
  ResetCause reset_cause_ = ResetCause::kUnknown;
  uint32_t session_id_ = 1;
  uint32_t soft_limit_index_ = UINT32_MAX;  // ResetState's limit_checked_index_
  uint8_t armed_limits_ = 0x0F;
  bool hello_pending_ = false;

  // Settings.
  SettingsOrigin settings_origin_ = SettingsOrigin::kDefaultsBlank;
  bool settings_unsaved_ = false;
  // A save: the image's next byte to write (kSettingsImageSize: none under way), and the CRC of
  // the bytes before it. The image is serialized from config_ on the fly, never held in RAM.
  uint16_t save_offset_ = kSettingsImageSize;
  uint16_t save_crc_ = 0;

  // Reset carry.
  ResetCarry own_carry_ = {0, 0, 0};
  ResetCarry* carry_ = &own_carry_;
  uint32_t previous_session_id_ = 0;
  uint32_t previous_done_index_ = 0;
};

class Controller : private ResetState, public ControllerHead {
 public:
  // ResetState starts all zero, the head from the arguments. The AVR does not call this: it
  // copies a head built at compile time into a controller left zero (ControllerHead).
  constexpr Controller(SerialRx& rx, SerialTx& tx, ControllerStorage& storage,
                       const ControllerConfig& config)
      : ResetState(), ControllerHead(rx, tx, storage, config) {}

  // Boot: the settings from the EEPROM image (kSettingsImageSize bytes), or the defaults when it
  // is blank (its first two bytes 0xFF) or corrupt (magic, version, count, CRC, or a value out
  // of range or failing in_range()); settings_origin() says which. The defaults are what the
  // settings are when this is called: the constructor's on the AVR, whose C runtime
  // re-initializes the object at every reset. A board whose Controller outlives its resets (the
  // simulated one) calls restore_defaults() first. Before boot(); ends any save under way.
  void load_settings(const uint8_t* image);
  // The settings back to `defaults` (what the RAM loses at a reset), before load_settings().
  void restore_defaults(const ControllerConfig& defaults);
  // A SAVE_SETTINGS in progress: the next byte to write (core/board.h's run_settings_save).
  bool settings_byte_due(uint16_t* address, uint8_t* value) const;
  void settings_byte_written();
  SettingsOrigin settings_origin() const { return settings_origin_; }
  // A save is under way (STATUS kFlagSettingsSaving).
  bool settings_saving() const { return save_offset_ < kSettingsImageSize; }
  // A setting was changed since the settings were loaded or saved (kFlagSettingsUnsaved).
  bool settings_unsaved() const { return settings_unsaved_; }

  // A simulated board whose time runs K times faster than the host's clock (sealsim --speed K)
  // stretches the link watchdog K times, so it stays link_timeout_ms of the host's time. K in Q8
  // (256: 1, a real board's); the setting itself is unchanged. Kept across load_settings().
  void set_link_timeout_scale_q8(uint16_t scale_q8) {
    link_timeout_scale_q8_ = scale_q8;
    derive_config();
  }

  // Where the reset carry lives; by default inside this object, which suits a simulated board
  // whose Controller outlives its resets. Call before boot().
  void use_reset_carry(ResetCarry* carry) { carry_ = carry; }

  // Power-on or reset: motors off, IDLE, queue empty, HELLO queued for sending. The previous
  // session's progress is taken from the reset carry unless the cause is power-on or brown-out.
  void boot(uint32_t session_id, ResetCause cause);

  // The fixed-rate loop: safety checks, reference, servo. Returns what the motors and valve get.
  ActuatorCommand control_tick(const SensorSample& in);

  // Drains received bytes, answers complete frames, sends pending HELLO/STATUS, one bounded step
  // a call (a reply sent, a frame handled, or up to kRxBytesPerService bytes decoded). Never
  // blocks; it stops reading while the TX ring lacks room for a worst-case reply, so no reply is
  // dropped.
  void service();

  // Received bytes one service() call decodes at most: a few thousand AVR cycles, and still many
  // times the 11.5 bytes a millisecond that 115200 baud brings, at several calls a period.
  static constexpr uint8_t kRxBytesPerService = 32;

  // Host-side observer for executed codes (the trace); null to switch off.
  void set_code_done_observer(CodeDoneObserver observer, void* context) {
    observer_ = observer;
    observer_context_ = context;
  }

  ControllerState state() const { return state_; }
  FaultCode fault() const { return fault_; }
  InternalFault internal_fault() const { return internal_fault_; }
  HoldReason hold_reason() const { return hold_reason_; }
  uint32_t session_id() const { return session_id_; }
  uint32_t ticks() const { return tick_; }
  const CodeQueue& queue() const { return queue_; }
  uint32_t end_index() const { return end_index_; }
  uint16_t underruns() const { return underruns_; }
  const LinkCounters& link() const { return link_; }
  const ControllerConfig& config() const { return config_; }
  HelloMsg hello() const;
  StatusMsg status() const;

  // Machine coordinates: homed (both axes) and the carriage in counts from machine zero (from
  // the power-up position until homed).
  bool homed() const { return homed_axes_ == (kHomeX | kHomeY); }
  uint8_t homed_axes() const { return homed_axes_; }
  __attribute__((noinline)) int32_t machine_x_counts() const { return sample_.encoder_x - zero_x_; }
  int32_t machine_y_counts() const { return sample_.encoder_y - zero_y_; }
  uint8_t fault_detail() const { return fault_detail_; }
  JobEnd job_end() const { return job_end_; }
  const MachineUnits& units() const { return units_; }
  uint8_t buttons() const { return buttons_; }  // debounced kButton* bits

  // Motion observers, relative to the job origin (for stats and tests).
  int32_t reference_x_counts() const { return reference_.position_x_counts(); }
  int32_t reference_y_counts() const { return reference_.position_y_counts(); }
  int32_t measured_x() const;
  int32_t measured_y() const;
  int32_t following_error_x_q8() const { return servo_x_.error_q8(); }
  int32_t following_error_y_q8() const { return servo_y_.error_q8(); }
  bool reference_moving() const { return reference_.moving(); }
  LatticePoint done_position() const { return done_position_; }

 private:
  void handle_frame(FrameStatus status);
  void handle_command(uint8_t type, uint8_t seq);
  DecodeResult empty_body_result() const;
  bool execute_command(uint8_t type, NakReason* reason);
  void handle_codes(uint8_t seq);
  void handle_settings(uint8_t type, uint8_t seq);
  bool set_setting(uint8_t id, int32_t value);
  uint8_t settings_image_byte(uint16_t offset) const;
  uint8_t settings_flags() const;
  // A change of counts_per_rev, lead_um or step_um: positions in counts no longer mean what
  // they did, so the machine is not homed any more.
  void on_geometry_changed();

  bool start_job(const StartMsg& start, NakReason* reason);
  void end_job();
  // PAUSE, RESUME and ABORT, from the host or the operator's buttons.
  bool pause(HoldReason reason);
  bool resume();
  void abort(JobEnd how);
  bool in_job() const {
    return state_ == ControllerState::kRunning || state_ == ControllerState::kStopping ||
           state_ == ControllerState::kHold;
  }
  bool in_travel() const {
    return state_ == ControllerState::kHoming || state_ == ControllerState::kMoving ||
           state_ == ControllerState::kJogging;
  }

  // Machine coordinates (controller_moves.cpp, controller_homing.cpp).
  bool execute_home(const HomeMsg& m, NakReason* reason);
  bool execute_move_to(const MoveToMsg& m, NakReason* reason);
  bool execute_jog(const JogMsg& m, NakReason* reason);
  void begin_travel(ControllerState state);
  bool jog_target(const JogMsg& m, int32_t from_x, int32_t from_y, int32_t* to_x, int32_t* to_y,
                  NakReason* reason) const;
  int32_t speed_q8_from_um_s(uint32_t um_s, int32_t fastest_q8) const;
  bool toward_pressed_switch(int32_t dx, int32_t dy) const;
  // (x, y) inside [0, travel] in counts (steps: false) or lattice steps (true).
  bool inside_travel(int32_t x, int32_t y, bool steps) const;
  ActuatorCommand run_travel();
  void finish_travel();
  void start_travel_axis(uint8_t axis, int32_t target, int32_t speed_q8);
  void begin_homing_axis();
  void homing_tick();
  void homing_failed(bool stuck);
  // At rest within `tolerance` of the arrived reference, or given up waiting (kSettleTicks).
  bool carriage_settled(int32_t x, int32_t y, int32_t tolerance) const;
  // Safety additions (controller_safety.cpp).
  void check_limits(const SensorSample& in);
  void debounce_buttons(uint8_t raw);
  FaultCode servo_fault(int32_t x, int32_t y);
  void reset_servos(int32_t x, int32_t y);
  bool check_servo_limits(int32_t x, int32_t y);
  __attribute__((noinline)) bool nozzle_settled() const { return tick_ - nozzle_tick_ >= config_.nozzle_settle_ms; }
  void set_nozzle(bool down);
  ActuatorCommand output(bool valve) const;
  uint32_t soft_limit_end(uint32_t available_end);
  void enter_state(ControllerState state);
  // `internal` says which invariant broke when `fault` is kInternal; kNone with every other fault.
  void enter_fault(FaultCode fault, InternalFault internal = InternalFault::kNone,
                   uint8_t detail = 0);
  ActuatorCommand run_motion();
  void complete_codes();
  bool code_reached(uint32_t index, LatticePoint target, bool settle) const;
  bool stalled(uint16_t* ticks, int16_t drive, int32_t counts, int32_t* last_counts) const;

  void send_ack(uint8_t seq);
  void send_nak(uint8_t seq, NakReason reason);
  void build_status();
  void fill_status(StatusMsg* status) const;
  void send_hello();
  template <typename Message>
  void send(const Message& message);
  void send_frame(uint8_t type, const uint8_t* body, size_t body_size, bool valid);

  void save_carry();
};

}  // namespace core
}  // namespace autoseal

#endif  // AUTOSEAL_CORE_CONTROLLER_H
