// The machine commands as a state machine (machine_session.h).
#include "autoseal/sender/machine_session.h"

#include <algorithm>
#include <cstdlib>

#include "autoseal/sender/settings_table.h"
#include "autoseal/sender/text_format.h"
#include "autoseal/sender/verdict.h"

namespace autoseal::sender {

namespace {

using Kind = MachineOp::Kind;

bool is_motion(Kind kind) {
  return kind == Kind::kHome || kind == Kind::kMoveTo || kind == Kind::kJog || kind == Kind::kJogStop;
}

const char* op_name(Kind kind) {
  switch (kind) {
    case Kind::kStatus: return "GET_STATUS";
    case Kind::kHome: return "HOME";
    case Kind::kMoveTo: return "MOVE_TO";
    case Kind::kJog: return "JOG";
    case Kind::kJogStop: return "JOG (stop)";
    case Kind::kGetSetting: return "GET_SETTING";
    case Kind::kSetSetting: return "SET_SETTING";
    case Kind::kSaveSettings: return "SAVE_SETTINGS";
    case Kind::kAbortJob: return "ABORT";
  }
  return "?";
}

const char* fault_hint(FaultCode fault) {
  switch (fault) {
    case FaultCode::kHomingFailed:
      return "Check the min switches and their wiring, then home again with `sealsend "
             "--clear-fault home`.";
    case FaultCode::kLimit:
      return "The machine position is no longer trusted (not homed). Jog off the switch "
             "(`sealsend --clear-fault jog`), then `sealsend home`.";
    case FaultCode::kSoftLimit:
      return "A move would have left the travel. Clear it with --clear-fault.";
    default:
      return "Remove the cause, then continue with --clear-fault.";
  }
}

}  // namespace

MachineOp MachineOp::home(uint8_t axes) {
  MachineOp op;
  op.kind = Kind::kHome;
  op.axes = axes;
  return op;
}

MachineOp MachineOp::move_to(int32_t x, int32_t y, uint32_t speed_um_s) {
  MachineOp op;
  op.kind = Kind::kMoveTo;
  op.x_counts = x;
  op.y_counts = y;
  op.speed_um_s = speed_um_s;
  return op;
}

MachineOp MachineOp::jog(int32_t dx, int32_t dy, uint32_t speed_um_s, bool continuous) {
  MachineOp op;
  op.kind = Kind::kJog;
  op.x_counts = dx;
  op.y_counts = dy;
  op.speed_um_s = speed_um_s;
  op.continuous = continuous;
  return op;
}

MachineOp MachineOp::jog_stop() {
  MachineOp op;
  op.kind = Kind::kJogStop;
  return op;
}

MachineOp MachineOp::get_setting(uint8_t id) {
  MachineOp op;
  op.kind = Kind::kGetSetting;
  op.setting_id = id;
  return op;
}

MachineOp MachineOp::set_setting(uint8_t id, int32_t value) {
  MachineOp op;
  op.kind = Kind::kSetSetting;
  op.setting_id = id;
  op.value = value;
  return op;
}

MachineOp MachineOp::save_settings() {
  MachineOp op;
  op.kind = Kind::kSaveSettings;
  return op;
}

MachineOp MachineOp::abort_job() {
  MachineOp op;
  op.kind = Kind::kAbortJob;
  return op;
}

std::string refusal_text(MessageType command, NakReason reason,
                         const std::optional<StatusMsg>& status,
                         const std::optional<MachineGeometry>& geometry) {
  const char* name = message_type_name(static_cast<uint8_t>(command));
  switch (reason) {
    case NakReason::kNotHomed:
      return format("the controller refused %s: not homed (machine zero unknown). Home it first "
                    "with `sealsend home`, or add --home to the job",
                    name);
    case NakReason::kOutsideTravel:
      return format("the controller refused %s: outside the travel (%s), or toward a limit switch "
                    "that is pressed",
                    name, geometry ? geometry->travel_text().c_str() : "its soft limits");
    case NakReason::kNotAtStart:
      return format("the controller refused %s: the carriage is not at the job's start point "
                    "(farther than the completion tolerance)",
                    name);
    case NakReason::kBadField:
      return format("the controller refused %s: a value out of range (BAD_FIELD)", name);
    case NakReason::kBadState: {
      std::string text = format("the controller refused %s: not allowed while it is %s", name,
                                status ? controller_state_name(status->state) : "busy");
      if (status && status->state == ControllerState::kFault) {
        text += format(" (%s); clear the fault with --clear-fault once its cause is gone",
                       fault_description(status->fault, status->internal_fault, status->fault_detail));
      } else if (status && (status->state == ControllerState::kRunning ||
                            status->state == ControllerState::kHold ||
                            status->state == ControllerState::kStopping)) {
        text += " (a job holds the machine: finish or abort it first)";
      }
      return text;
    }
    case NakReason::kUnknownType:
      return format("the controller does not know %s: its firmware predates this command "
                    "(update the firmware)",
                    name);
    default:
      return format("the controller refused %s (%s): host and firmware disagree about the protocol",
                    name, nak_reason_name(reason));
  }
}

MachineSession::MachineSession(const MachineOptions& options, LinkWriter& writer,
                               SessionObserver& observer)
    : options_(options),
      observer_(observer),
      rtt_(options.timing.initial_rto, options.timing.min_rto, options.timing.max_rto),
      link_(writer, observer, stats_, options.first_seq),
      commands_(link_, rtt_, stats_),
      clear_fault_(options.clear_fault) {
  rx_raw_.reserve(kMaxWireFrameSize * 2);
}

std::optional<MachineGeometry> MachineSession::geometry() const {
  if (!hello_) return std::nullopt;
  return MachineGeometry::of(*hello_);
}

std::optional<int32_t> MachineSession::setting(uint8_t id) const {
  return id < settings_.size() ? settings_[id] : std::nullopt;
}

bool MachineSession::idle() const {
  return phase_ == MachinePhase::kReady && !op_ && queue_.empty() && !closing_;
}

// --- lifecycle ----------------------------------------------------------------------------------

void MachineSession::begin(TimePoint now) {
  if (phase_ != MachinePhase::kNotStarted) return;
  phase_ = MachinePhase::kConnecting;
  wait_.begin(now, options_.timing.connect_probe_after, options_.timing.connect_probe_interval,
              options_.timing.connect_timeout);
}

void MachineSession::enqueue(const MachineOp& op, TimePoint now) {
  if (phase_ == MachinePhase::kFinished || phase_ == MachinePhase::kAborting) return;
  queue_.push_back(op);
  start_next(now);
}

void MachineSession::close(TimePoint now) {
  if (phase_ == MachinePhase::kFinished) return;
  if (jog_active_) queue_.push_back(MachineOp::jog_stop());
  closing_ = true;
  start_next(now);
}

void MachineSession::finish(ExitCode code, const std::string& message) {
  if (phase_ == MachinePhase::kFinished) return;
  phase_ = MachinePhase::kFinished;
  commands_.drop();
  jog_active_ = false;
  outcome_.code = code;
  outcome_.message = message;
  if (last_status_ && motors_off(last_status_->state)) outcome_.motors_off_confirmed = true;
}

void MachineSession::fail(ExitCode code, const std::string& message) { finish(code, message); }

void MachineSession::notice(Severity severity, const char* kind, const std::string& text) {
  observer_.on_notice(severity, kind, text);
}

std::string MachineSession::what_op() const { return op_ ? op_name(op_->kind) : "the session"; }

void MachineSession::request_abort(TimePoint now) {
  if (phase_ == MachinePhase::kFinished) return;
  ++abort_requests_;
  if (phase_ == MachinePhase::kAborting) {
    if (abort_requests_ > 1) {
      finish(ExitCode::kAborted,
             "aborted by the user; gave up waiting after a second interrupt: motors off NOT "
             "confirmed, check the robot and use the e-stop if it moves");
    }
    return;
  }
  const bool moving = jog_active_ || (op_ && is_motion(op_->kind)) ||
                      (last_status_ && (last_status_->state == ControllerState::kHoming ||
                                        last_status_->state == ControllerState::kMoving ||
                                        last_status_->state == ControllerState::kJogging));
  if (!moving) {
    finish(ExitCode::kAborted, "interrupted by the user; nothing was moving");
    return;
  }
  phase_ = MachinePhase::kAborting;
  queue_.clear();
  jog_active_ = false;
  commands_.issue(AbortMsg{}, now, options_.timing.abort_timeout);
}

void MachineSession::on_port_failed(const std::string& reason, TimePoint /*now*/) {
  if (phase_ == MachinePhase::kFinished) return;
  const bool moving = jog_active_ || (op_ && is_motion(op_->kind)) || phase_ == MachinePhase::kAborting;
  if (moving) {
    finish(ExitCode::kLinkLost,
           "the port failed while the carriage moved (" + reason +
               "); the controller's link timeout stops it by itself");
  } else {
    finish(ExitCode::kPortError, "port error: " + reason);
  }
}

// --- timers -------------------------------------------------------------------------------------

void MachineSession::service(TimePoint now) {
  if (phase_ == MachinePhase::kNotStarted || phase_ == MachinePhase::kFinished) return;
  if (phase_ == MachinePhase::kConnecting) {
    if (wait_.serve(now, link_)) finish(ExitCode::kPortError, wait_.give_up_message());
    return;
  }
  if (commands_.service(now) == CommandChannel::Due::kGaveUp) {
    on_command_timeout(now);
    if (phase_ == MachinePhase::kFinished) return;
  }
  if (jog_active_ && phase_ == MachinePhase::kReady && now >= next_refresh_) {
    // The same direction and speed again: the controller's dead-man restarts.
    commands_.issue(jog_, now, options_.timing.command_timeout);
    next_refresh_ = now + options_.timing.jog_refresh;
    return;
  }
  if ((phase_ == MachinePhase::kWatching || phase_ == MachinePhase::kReady) && now >= next_poll_) {
    poll(now);
  }
  if (keeps_link_alive() && now >= keepalive_due()) {
    // Nothing went out for poll_interval: a command still waiting for its answer (a GET_STATUS
    // whose STATUS was lost, a HOME whose ACK was lost) goes again now with its seq, sooner than
    // its retry at the RTO, so the controller's link watchdog hears the host at the poll rate
    // however many answers the line loses.
    if (commands_.active()) {
      commands_.retransmit(now);
    } else if (phase_ == MachinePhase::kWatching || phase_ == MachinePhase::kReady) {
      poll(now);
    }
  }
}

// Not while a settings command waits (nothing moves in IDLE, and a SAVE_SETTINGS sent again
// starts its EEPROM write over): that one keeps its retries at the RTO.
bool MachineSession::keeps_link_alive() const {
  switch (phase_) {
    case MachinePhase::kReady:
    case MachinePhase::kWatching:
    case MachinePhase::kAborting:
      return true;
    case MachinePhase::kCommanding:
      return op_ && (is_motion(op_->kind) || op_->kind == Kind::kAbortJob);
    default:
      return false;
  }
}

TimePoint MachineSession::keepalive_due() const {
  return link_.last_tx() + options_.timing.poll_interval;
}

void MachineSession::poll(TimePoint now) {
  next_poll_ = now + options_.timing.poll_interval;
  if (commands_.active()) return;
  commands_.issue(GetStatusMsg{}, now, options_.timing.command_timeout);
}

TimePoint MachineSession::next_deadline() const {
  switch (phase_) {
    case MachinePhase::kNotStarted:
    case MachinePhase::kFinished:
      return TimePoint::max();
    case MachinePhase::kConnecting:
      return wait_.next_deadline();
    default:
      break;
  }
  TimePoint t = commands_.next_deadline();
  if (phase_ == MachinePhase::kWatching || phase_ == MachinePhase::kReady) t = std::min(t, next_poll_);
  if (jog_active_ && phase_ == MachinePhase::kReady) t = std::min(t, next_refresh_);
  if (keeps_link_alive() && (commands_.active() || phase_ == MachinePhase::kWatching ||
                             phase_ == MachinePhase::kReady)) {
    t = std::min(t, keepalive_due());
  }
  return t;
}

void MachineSession::on_command_timeout(TimePoint /*now*/) {
  const char* name = message_type_name(static_cast<uint8_t>(commands_.type()));
  switch (phase_) {
    case MachinePhase::kQuerying:
      finish(ExitCode::kPortError,
             format("the controller stopped answering (%s unanswered) before any command", name));
      return;
    case MachinePhase::kAborting:
      finish(ExitCode::kLinkLost,
             "aborted by the user; ABORT was NOT confirmed: the controller's link timeout stops "
             "the motors by itself, but check the robot and use the e-stop if it moves");
      return;
    default:
      finish(ExitCode::kLinkLost,
             format("link lost: %s unanswered for %.1f s; the controller's link timeout stops any "
                    "motion by itself",
                    name, seconds_of(commands_.window())));
      return;
  }
}

// --- operations ---------------------------------------------------------------------------------

void MachineSession::start_next(TimePoint now) {
  if (phase_ != MachinePhase::kReady || op_) return;
  if (queue_.empty()) {
    if (closing_) finish(ExitCode::kDone, "");
    return;
  }
  op_ = queue_.front();
  queue_.pop_front();
  link_stop_retries_ = 0;
  issue_op(now);
}

void MachineSession::issue_op(TimePoint now) {
  phase_ = MachinePhase::kCommanding;
  saw_motion_ = false;
  const MachineOp& op = *op_;
  const Duration window = options_.timing.command_timeout;
  if (is_motion(op.kind)) jog_active_ = false;
  switch (op.kind) {
    case Kind::kStatus:
      commands_.issue(GetStatusMsg{}, now, window);
      return;
    case Kind::kHome:
      commands_.issue(HomeMsg{op.axes}, now, window);
      return;
    case Kind::kMoveTo:
      commands_.issue(MoveToMsg{op.x_counts, op.y_counts, op.speed_um_s}, now, window);
      return;
    case Kind::kJog:
      commands_.issue(JogMsg{op.x_counts, op.y_counts, op.speed_um_s,
                             static_cast<uint8_t>(op.continuous ? 1 : 0)},
                      now, window);
      return;
    case Kind::kJogStop:
      commands_.issue(JogMsg{0, 0, 0, 0}, now, window);
      return;
    case Kind::kGetSetting:
      commands_.issue(GetSettingMsg{op.setting_id}, now, window);
      return;
    case Kind::kSetSetting:
      commands_.issue(SetSettingMsg{op.setting_id, op.value}, now, window);
      return;
    case Kind::kSaveSettings:
      commands_.issue(SaveSettingsMsg{}, now, window);
      return;
    case Kind::kAbortJob:
      abort_reissues_ = 0;
      commands_.issue(AbortMsg{}, now, window);
      return;
  }
}

void MachineSession::op_done(TimePoint now) {
  op_.reset();
  saw_motion_ = false;
  phase_ = MachinePhase::kReady;
  next_poll_ = now + options_.timing.poll_interval;
  start_next(now);
}

void MachineSession::op_accepted(const AckMsg& ack, TimePoint now) {
  const MachineOp& op = *op_;
  next_poll_ = now + options_.timing.poll_interval;
  switch (op.kind) {
    case Kind::kHome:
      saw_motion_ = ack.state == ControllerState::kHoming;
      phase_ = MachinePhase::kWatching;
      notice(Severity::kInfo, "homing", "homing: seeking the min switches (Y first, then X)");
      return;
    case Kind::kMoveTo:
    case Kind::kJogStop:
      phase_ = MachinePhase::kWatching;
      return;
    case Kind::kJog:
      if (op.continuous) {
        jog_ = JogMsg{op.x_counts, op.y_counts, op.speed_um_s, 1};
        jog_active_ = ack.state == ControllerState::kJogging;
        next_refresh_ = now + options_.timing.jog_refresh;
        op_done(now);
      } else {
        phase_ = MachinePhase::kWatching;
      }
      return;
    case Kind::kSetSetting:
      if (op.setting_id < settings_.size()) settings_[op.setting_id] = op.value;
      op_done(now);
      return;
    case Kind::kSaveSettings:
      phase_ = MachinePhase::kWatching;
      return;
    case Kind::kAbortJob:
      if (motors_off(ack.state)) {
        op_done(now);
      } else if (++abort_reissues_ <= CommandChannel::kMaxReissues) {
        commands_.reissue(AbortMsg{}, now);  // taken for a repeat: again with a fresh seq
      } else {
        fail(ExitCode::kPortError,
             format("the controller acknowledged ABORT three times without stopping (state %s)",
                    controller_state_name(ack.state)));
      }
      return;
    case Kind::kStatus:
    case Kind::kGetSetting:
      return;  // answered by STATUS and SETTING
  }
}

void MachineSession::watch_status(const StatusMsg& status, TimePoint now) {
  const MachineOp& op = *op_;
  if (status.state == ControllerState::kFault && op.kind != Kind::kSaveSettings) {
    fault_ending(status, op_name(op.kind));
    return;
  }
  const bool homed = (status.flags & kFlagHomed) != 0;
  switch (op.kind) {
    case Kind::kHome:
      if (status.state == ControllerState::kHoming) {
        saw_motion_ = true;
      } else if (status.state == ControllerState::kIdle) {
        if (homed) {
          notice(Severity::kInfo, "homed", "homed: machine zero set");
          op_done(now);
        } else if (status.hold_reason == HoldReason::kLinkLost) {
          retry_after_link_stop(now);
        } else {
          fail(ExitCode::kControllerFault,
               "homing ended without setting machine zero: the controller is IDLE and not homed "
               "(the board's abort button, or an ABORT, stopped it)");
        }
      } else {
        fail(ExitCode::kControllerFault,
             format("homing ended in state %s", controller_state_name(status.state)));
      }
      return;
    case Kind::kMoveTo:
      if (status.state == ControllerState::kMoving) {
        saw_motion_ = true;
      } else if (status.state == ControllerState::kIdle) {
        const auto g = geometry();
        const int32_t near = g ? std::max<int32_t>(1, g->counts_per_step / 4) : 120;
        const int64_t ex = static_cast<int64_t>(status.machine_x_counts) - op.x_counts;
        const int64_t ey = static_cast<int64_t>(status.machine_y_counts) - op.y_counts;
        if (std::llabs(ex) > near || std::llabs(ey) > near) {
          if (status.hold_reason == HoldReason::kLinkLost) {
            retry_after_link_stop(now);
            return;
          }
          fail(ExitCode::kControllerFault,
               format("the travel move stopped short at %s (target %s): the board's abort button "
                      "(or an ABORT) stopped it",
                      g ? mm_text({g->mm_of_counts(status.machine_x_counts),
                                   g->mm_of_counts(status.machine_y_counts)}).c_str() : "?",
                      g ? mm_text({g->mm_of_counts(op.x_counts), g->mm_of_counts(op.y_counts)}).c_str()
                        : "?"));
        } else {
          op_done(now);
        }
      } else {
        fail(ExitCode::kControllerFault,
             format("the travel move ended in state %s", controller_state_name(status.state)));
      }
      return;
    case Kind::kJog:
    case Kind::kJogStop:
      if (status.state == ControllerState::kJogging) {
        saw_motion_ = true;
      } else if (status.state == ControllerState::kIdle) {
        op_done(now);
      } else {
        fail(ExitCode::kControllerFault,
             format("the jog ended in state %s", controller_state_name(status.state)));
      }
      return;
    case Kind::kSaveSettings:
      if ((status.flags & (kFlagSettingsSaving | kFlagSettingsUnsaved)) == 0 &&
          status.settings_origin == SettingsOrigin::kStored) {
        notice(Severity::kInfo, "saved", "settings saved to the controller's EEPROM");
        op_done(now);
      }
      return;
    default:
      return;
  }
}

// The controller's link watchdog braked the move to rest (STATUS: IDLE, hold_reason link lost):
// the line lost the host's frames for link_timeout_ms, nothing else went wrong, so the same move
// goes again with a fresh seq, up to kMaxLinkStopRetries times. A stop by the abort button or an
// ABORT (hold_reason none) or a fault (FAULT) is never retried.
void MachineSession::retry_after_link_stop(TimePoint now) {
  const bool homing = op_->kind == Kind::kHome;
  if (link_stop_retries_ >= kMaxLinkStopRetries) {
    fail(ExitCode::kLinkLost,
         format("link lost: the controller's link watchdog stopped %s %d times (it heard no valid "
                "frame for its link timeout); the line loses too many frames: check the cable, the "
                "port and the baud rate",
                homing ? "homing" : "the travel move", link_stop_retries_ + 1));
    return;
  }
  ++link_stop_retries_;
  notice(Severity::kWarning, "link_stop",
         format("the controller's link watchdog stopped %s (frames lost on the line); %s again "
                "(retry %d of %d)",
                homing ? "homing" : "the travel move", homing ? "homing" : "moving",
                link_stop_retries_, kMaxLinkStopRetries));
  issue_op(now);
}

void MachineSession::fault_ending(const StatusMsg& status, const std::string& during) {
  outcome_.fault = status.fault;
  outcome_.internal_fault = status.internal_fault;
  outcome_.fault_detail = status.fault_detail;
  outcome_.motors_off_confirmed = true;
  fail(ExitCode::kControllerFault,
       format("controller FAULT during %s: %s; its motors are off and the fault is latched. %s",
              during.c_str(), fault_description(status.fault, status.internal_fault, status.fault_detail),
              fault_hint(status.fault)));
}

void MachineSession::refuse(const NakMsg& nak, MessageType type, TimePoint now) {
  outcome_.refusal = nak.reason;
  const bool named = nak.reason == NakReason::kNotHomed || nak.reason == NakReason::kOutsideTravel ||
                     nak.reason == NakReason::kNotAtStart || nak.reason == NakReason::kBadField ||
                     nak.reason == NakReason::kBadState;
  std::string text = refusal_text(type, nak.reason, last_status_, geometry());
  if (type == MessageType::kSetSetting && nak.reason == NakReason::kBadField && op_) {
    if (const SettingInfo* s = setting_by_id(op_->setting_id)) {
      text = format("the controller refused %s = %d (BAD_FIELD): outside its range %s, or it makes "
                    "the set inconsistent (counts_per_rev * step_um / lead_um must be 1..65535)",
                    s->name, op_->value, range_text(*s).c_str());
    }
  } else if (type == MessageType::kGetSetting && nak.reason == NakReason::kBadField && op_) {
    text = format("the controller has no setting %u (BAD_FIELD): its firmware has another list",
                  op_->setting_id);
  }
  if (named && !options_.refusals_end_session) {
    outcome_.refusal.reset();
    notice(Severity::kWarning, "refused", text);
    op_done(now);
    return;
  }
  fail(named ? ExitCode::kControllerFault : ExitCode::kPortError, text);
}

// --- receiving ----------------------------------------------------------------------------------

void MachineSession::on_bytes(std::span<const uint8_t> bytes, TimePoint now) {
  if (phase_ == MachinePhase::kConnecting) wait_.feed(bytes);
  for (const uint8_t byte : bytes) {
    ++stats_.rx_bytes;
    if (phase_ == MachinePhase::kNotStarted || phase_ == MachinePhase::kFinished) continue;
    receive_byte(byte, now);
  }
}

void MachineSession::receive_byte(uint8_t byte, TimePoint now) {
  if (rx_raw_.size() < 1024) rx_raw_.push_back(byte);
  const FrameStatus status = decoder_.push(byte);
  if (status == FrameStatus::kPending) {
    if (byte == kFrameDelimiter) rx_raw_.clear();
    return;
  }
  if (status == FrameStatus::kFrame) {
    observer_.on_frame_received(decoder_.type(), decoder_.seq(), rx_raw_);
    handle_frame(decoder_.type(), decoder_.body(), decoder_.body_size(), now);
  } else {
    ++stats_.invalid_frames;
    observer_.on_invalid_frame("invalid frame", rx_raw_);
  }
  rx_raw_.clear();
}

void MachineSession::handle_frame(uint8_t type, const uint8_t* body, size_t size, TimePoint now) {
  auto route = [&]<typename Message>(Message message, const char* problem,
                                     void (MachineSession::*handler)(const Message&, TimePoint)) {
    if (decode_message(type, body, size, &message) != DecodeResult::kOk) {
      ++stats_.invalid_frames;
      observer_.on_invalid_frame(problem, rx_raw_);
      return;
    }
    ++stats_.rx_frames;
    ++stats_.rx_by_type[type & 0x0F];
    (this->*handler)(message, now);
  };
  switch (static_cast<MessageType>(type)) {
    case MessageType::kHello: return route(HelloMsg{}, "bad HELLO body", &MachineSession::on_hello);
    case MessageType::kAck: return route(AckMsg{}, "bad ACK body", &MachineSession::on_ack);
    case MessageType::kNak: return route(NakMsg{}, "bad NAK body", &MachineSession::on_nak);
    case MessageType::kStatus: return route(StatusMsg{}, "bad STATUS body", &MachineSession::on_status);
    case MessageType::kSetting: return route(SettingMsg{}, "bad SETTING body", &MachineSession::on_setting);
    default:
      ++stats_.invalid_frames;
      observer_.on_invalid_frame("unknown message type", rx_raw_);
      return;
  }
}

void MachineSession::on_hello(const HelloMsg& hello, TimePoint now) {
  if (hello_ && hello.session_id == hello_->session_id) return;  // a repeated CONNECT's answer
  const bool connected = hello_.has_value() && phase_ != MachinePhase::kConnecting &&
                         phase_ != MachinePhase::kQuerying;
  hello_ = hello;
  observer_.on_hello(hello);
  if (connected) {
    finish(ExitCode::kControllerReset,
           format("the controller reset (new session 0x%08X, %s): its motors are off and it is no "
                  "longer homed; run `sealsend home` again",
                  hello.session_id, reset_cause_name(hello.reset_cause)));
    return;
  }
  if (hello.protocol_version != kProtocolVersion) {
    finish(ExitCode::kPortError,
           format("the controller speaks protocol version %u, this sealsend speaks version %u; "
                  "update the firmware or sealsend so they match. Nothing was sent.",
                  hello.protocol_version, kProtocolVersion));
    return;
  }
  settings_.assign(hello.settings_count, std::nullopt);
  phase_ = MachinePhase::kQuerying;
  commands_.issue(GetStatusMsg{}, now, options_.timing.command_timeout);
}

void MachineSession::on_status(const StatusMsg& status, TimePoint now) {
  if (!hello_ || status.session_id != hello_->session_id) return;
  last_status_ = status;
  observer_.on_status(status);
  const bool ours = commands_.waiting_for(MessageType::kGetStatus);
  if (ours) commands_.drop();
  switch (phase_) {
    case MachinePhase::kQuerying:
      if (!ours) return;
      if (status.state == ControllerState::kFault && clear_fault_) {
        clear_fault_ = false;
        notice(Severity::kWarning, "clear_fault",
               format("the controller is in FAULT (%s); sending CLEAR_FAULT as asked",
                      fault_description(status.fault, status.internal_fault, status.fault_detail)));
        commands_.issue(ClearFaultMsg{}, now, options_.timing.command_timeout);
        return;
      }
      phase_ = MachinePhase::kReady;
      next_poll_ = now + options_.timing.poll_interval;
      start_next(now);
      return;
    case MachinePhase::kCommanding:
      if (op_ && op_->kind == Kind::kStatus && ours) op_done(now);
      return;
    case MachinePhase::kWatching:
      watch_status(status, now);
      return;
    case MachinePhase::kReady:
      if (jog_active_ && status.state != ControllerState::kJogging) {
        jog_active_ = false;
        if (status.state == ControllerState::kFault) {
          fault_ending(status, "the jog");
          return;
        }
        notice(Severity::kInfo, "jog_stopped",
               format("the jog stopped (controller %s): at the travel's end or by the board",
                      controller_state_name(status.state)));
      }
      return;
    case MachinePhase::kAborting:
      if (motors_off(status.state)) {
        outcome_.motors_off_confirmed = true;
        finish(ExitCode::kAborted, format("aborted by the user; motors off confirmed (controller %s)",
                                          controller_state_name(status.state)));
      }
      return;
    default:
      return;
  }
}

void MachineSession::on_setting(const SettingMsg& setting, TimePoint now) {
  if (!commands_.waiting_for(MessageType::kGetSetting) || setting.request_seq != commands_.seq()) {
    return;  // an answer to a GET_SETTING we no longer wait for
  }
  commands_.drop();
  if (setting.id < settings_.size()) settings_[setting.id] = setting.value;
  if (phase_ == MachinePhase::kCommanding && op_ && op_->kind == Kind::kGetSetting) op_done(now);
}

void MachineSession::on_ack(const AckMsg& ack, TimePoint now) {
  if (!hello_ || ack.session_id != hello_->session_id) return;
  link_.note_acked(ack.acked_seq, now, rtt_);
  const MessageType type = commands_.type();
  if (!commands_.take_ack(ack)) return;
  switch (phase_) {
    case MachinePhase::kAborting:
      if (motors_off(ack.state)) {
        outcome_.motors_off_confirmed = true;
        finish(ExitCode::kAborted, format("aborted by the user; motors off confirmed (controller %s)",
                                          controller_state_name(ack.state)));
      } else if (++abort_reissues_ <= CommandChannel::kMaxReissues) {
        commands_.reissue(AbortMsg{}, now);
      } else {
        finish(ExitCode::kPortError,
               format("the controller acknowledged ABORT three times without stopping (state %s)",
                      controller_state_name(ack.state)));
      }
      return;
    case MachinePhase::kQuerying:  // CLEAR_FAULT
      commands_.issue(GetStatusMsg{}, now, options_.timing.command_timeout);
      return;
    case MachinePhase::kCommanding:
      if (op_) op_accepted(ack, now);
      return;
    case MachinePhase::kReady:
      if (type == MessageType::kJog && jog_active_ && ack.state != ControllerState::kJogging) {
        jog_active_ = false;  // the next STATUS says why
        poll(now);
      }
      return;
    default:
      return;
  }
}

void MachineSession::on_nak(const NakMsg& nak, TimePoint now) {
  if (!hello_ || nak.session_id != hello_->session_id) return;
  const auto reason = static_cast<uint8_t>(nak.reason);
  if (reason < stats_.naks.size()) ++stats_.naks[reason];
  if (nak.reason == NakReason::kCorruptFrame) {
    if (commands_.active()) commands_.retransmit(now);
    return;
  }
  link_.note_refused(nak.rejected_seq);
  const MessageType type = commands_.type();
  if (!commands_.take_refusal(nak)) return;
  switch (phase_) {
    case MachinePhase::kQuerying:
      if (type == MessageType::kClearFault) {
        fail(ExitCode::kControllerFault,
             "the controller refused CLEAR_FAULT: the fault's cause (e.g. the e-stop) is still "
             "active; its motors are off. Remove the cause and run again.");
      } else {
        fail(ExitCode::kPortError, refusal_text(type, nak.reason, last_status_, geometry()));
      }
      return;
    case MachinePhase::kCommanding:
      refuse(nak, type, now);
      return;
    case MachinePhase::kReady:
      if (type == MessageType::kJog) {
        jog_active_ = false;
        notice(Severity::kInfo, "jog_stopped",
               refusal_text(type, nak.reason, last_status_, geometry()));
      }
      return;
    default:
      fail(ExitCode::kPortError, refusal_text(type, nak.reason, last_status_, geometry()));
      return;
  }
}

}  // namespace autoseal::sender
