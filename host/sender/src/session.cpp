#include "autoseal/sender/session.h"

#include <algorithm>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <stdexcept>
#include <string>

#include "autoseal/sender/text_format.h"

namespace autoseal::sender {

namespace {

using std::chrono::duration_cast;
using std::chrono::milliseconds;


double seconds_of(Duration d) { return static_cast<double>(d.count()) / 1e6; }

const char* frame_problem(FrameStatus status) {
  switch (status) {
    case FrameStatus::kBadCobs: return "bad COBS";
    case FrameStatus::kTooLong: return "frame too long";
    case FrameStatus::kTooShort: return "frame too short";
    case FrameStatus::kBadLength: return "length byte disagrees with the frame";
    case FrameStatus::kBadCrc: return "bad CRC";
    case FrameStatus::kPending:
    case FrameStatus::kFrame: break;
  }
  return "invalid frame";
}

bool answered_by_ack(MessageType type) {
  return type == MessageType::kStart || type == MessageType::kPause ||
         type == MessageType::kResume || type == MessageType::kAbort ||
         type == MessageType::kClearFault;
}

bool motors_off(ControllerState state) {
  return state == ControllerState::kIdle || state == ControllerState::kFault;
}

const char* state_name(std::optional<ControllerState> state) {
  return state ? controller_state_name(*state) : "unknown";
}

}  // namespace

const char* phase_name(Phase phase) {
  switch (phase) {
    case Phase::kNotStarted: return "not started";
    case Phase::kConnecting: return "connecting";
    case Phase::kQuerying: return "querying";
    case Phase::kClearing: return "clearing";
    case Phase::kStarting: return "starting";
    case Phase::kStreaming: return "streaming";
    case Phase::kFinishing: return "finishing";
    case Phase::kAborting: return "aborting";
    case Phase::kFinished: return "finished";
  }
  return "unknown";
}

StreamSession::StreamSession(const Job& job, const SessionOptions& options, LinkWriter& writer,
                             SessionObserver& observer)
    : job_(job),
      options_(options),
      writer_(writer),
      observer_(observer),
      end_(static_cast<uint32_t>(job.codes.size())),
      next_seq_(options.first_seq),
      rtt_(options.timing.initial_rto, options.timing.min_rto, options.timing.max_rto) {
  if (job.codes.size() > UINT32_MAX || job.first_index >= job.codes.size()) {
    throw std::invalid_argument("StreamSession: the job needs first_index < number of codes");
  }
  next_to_send_ = acked_next_ = done_ = high_sent_ = window_end_ = job.first_index;
  rx_raw_.reserve(kMaxWireFrameSize * 2);
}

// --- sending ----------------------------------------------------------------------------------

void StreamSession::send_wire(std::span<const uint8_t> frame, uint8_t type, uint8_t seq,
                              TimePoint now) {
  // A leading delimiter ends whatever line noise the controller's decoder holds, so a garbage
  // burst on an idle line costs nothing instead of the frame after it (docs/protocol.md, "Host
  // behaviour").
  uint8_t buffer[kMaxWireFrameSize + 1];
  buffer[0] = kFrameDelimiter;
  std::copy(frame.begin(), frame.end(), buffer + 1);
  const std::span<const uint8_t> wire(buffer, frame.size() + 1);
  writer_.write(wire);
  stats_.tx_bytes += wire.size();
  ++stats_.tx_frames;
  ++stats_.tx_by_type[type & 0x0F];
  if (type == static_cast<uint8_t>(MessageType::kCodes)) stats_.tx_code_bytes += wire.size();
  if (type == static_cast<uint8_t>(MessageType::kHeartbeat)) {
    stats_.tx_heartbeat_bytes += wire.size();
  }
  last_tx_ = now;
  observer_.on_frame_sent(type, seq, wire);
}

template <typename Message>
uint8_t StreamSession::send_message(const Message& message, TimePoint now) {
  uint8_t wire[kMaxWireFrameSize];
  const uint8_t seq = next_seq_++;
  const size_t size = encode_message(message, seq, wire, sizeof wire);
  if (size == 0) {
    throw std::logic_error("sealsend tried to encode an invalid message");
  }
  SentFrame& entry = sent_[seq];
  entry = SentFrame{};
  entry.valid = true;
  entry.in_job = job_started_;
  entry.type = Message::kType;
  entry.sent = now;
  entry.generation = generation_;
  send_wire(std::span<const uint8_t>(wire, size), static_cast<uint8_t>(Message::kType), seq, now);
  return seq;
}

namespace {
template <typename Message>
std::vector<uint8_t> encode_to_vector(const Message& message, uint8_t seq) {
  std::vector<uint8_t> wire(kMaxWireFrameSize);
  wire.resize(encode_message(message, seq, wire.data(), wire.size()));
  return wire;
}
}  // namespace

template <typename Message>
void StreamSession::issue_command(const Message& message, TimePoint now, Duration give_up_after) {
  const uint8_t seq = send_message(message, now);
  command_.active = true;
  command_.type = Message::kType;
  command_.seq = seq;
  command_.wire = encode_to_vector(message, seq);
  command_.first_sent = now;
  command_.window = give_up_after;
  command_.deadline = now + command_retry_interval();
  command_.give_up = now + give_up_after;
  command_.reissues = 0;
}

void StreamSession::retransmit_command(TimePoint now) {
  static constexpr uint8_t kFlush[1] = {kFrameDelimiter};
  writer_.write(kFlush);
  writer_.write(command_.wire);
  stats_.tx_bytes += command_.wire.size() + 1;
  ++stats_.tx_frames;
  ++stats_.tx_by_type[static_cast<uint8_t>(command_.type) & 0x0F];
  ++stats_.command_retransmits;
  last_tx_ = now;
  sent_[command_.seq].retransmitted = true;
  observer_.on_frame_sent(static_cast<uint8_t>(command_.type), command_.seq, command_.wire);
  command_.deadline = now + command_retry_interval();
}

// However far the RTO has backed off on a lossy line, a command gets at least eight tries before
// it is given up (a command frame is 8 to 16 bytes: retrying is cheap).
Duration StreamSession::command_retry_interval() const {
  return std::min<Duration>(rtt_.rto(), command_.window / 8);
}

void StreamSession::send_start(TimePoint now) {
  phase_ = Phase::kStarting;
  start_sent_ = true;
  issue_command(StartMsg{job_.first_index, end_}, now, options_.timing.prejob_command_timeout);
}

// --- receiving --------------------------------------------------------------------------------

void StreamSession::on_bytes(std::span<const uint8_t> bytes, TimePoint now) {
  for (const uint8_t byte : bytes) {
    ++stats_.rx_bytes;
    if (phase_ == Phase::kNotStarted || phase_ == Phase::kFinished) continue;
    if (rx_raw_.size() < 1024) rx_raw_.push_back(byte);
    const FrameStatus status = decoder_.push(byte);
    if (status == FrameStatus::kPending) {
      if (byte == kFrameDelimiter) rx_raw_.clear();
      continue;
    }
    if (status == FrameStatus::kFrame) {
      observer_.on_frame_received(decoder_.type(), decoder_.seq(), rx_raw_);
      handle_frame(decoder_.type(), decoder_.seq(), decoder_.body(), decoder_.body_size(), now);
    } else {
      handle_invalid(frame_problem(status), now);
    }
    rx_raw_.clear();
  }
  pump(now);
}

void StreamSession::handle_invalid(const char* problem, TimePoint /*now*/) {
  ++stats_.invalid_frames;
  quality(false);
  observer_.on_invalid_frame(problem, rx_raw_);
}

void StreamSession::handle_frame(uint8_t type, uint8_t /*seq*/, const uint8_t* body, size_t size,
                                 TimePoint now) {
  auto accept = [&] {
    last_rx_ = now;
    ++stats_.rx_frames;
    ++stats_.rx_by_type[type & 0x0F];
    quality(true);
  };
  switch (static_cast<MessageType>(type)) {
    case MessageType::kHello: {
      HelloMsg m{};
      if (decode_message(type, body, size, &m) != DecodeResult::kOk) {
        return handle_invalid("bad HELLO body", now);
      }
      accept();
      return on_hello_msg(m, now);
    }
    case MessageType::kAck: {
      AckMsg m{};
      if (decode_message(type, body, size, &m) != DecodeResult::kOk) {
        return handle_invalid("bad ACK body", now);
      }
      accept();
      return on_ack_msg(m, now);
    }
    case MessageType::kNak: {
      NakMsg m{};
      if (decode_message(type, body, size, &m) != DecodeResult::kOk) {
        return handle_invalid("bad NAK body", now);
      }
      accept();
      return on_nak_msg(m, now);
    }
    case MessageType::kStatus: {
      StatusMsg m{};
      if (decode_message(type, body, size, &m) != DecodeResult::kOk) {
        return handle_invalid("bad STATUS body", now);
      }
      accept();
      return on_status_msg(m, now);
    }
    default:
      return handle_invalid(is_host_message(type) ? "a host message type from the controller"
                                                  : "unknown message type",
                            now);
  }
}

bool StreamSession::same_session(uint32_t session_id, TimePoint now) {
  if (session_id_ == 0) return false;  // nothing is known before HELLO
  if (session_id == session_id_) return true;
  if (start_sent_) {
    suspect_reset(session_id, format("a frame carried session id 0x%08X instead of 0x%08X",
                                     session_id, session_id_),
                  now);
  }
  return false;  // before START the HELLO that follows a reboot restarts the handshake
}

void StreamSession::suspect_reset(uint32_t new_session, const std::string& how, TimePoint now) {
  if (reset_pending_) return;
  // The rebooted controller's HELLO (lost, or still to come) names how far the old session got;
  // ask for it, and stop sending anything else meanwhile.
  reset_pending_ = true;
  reset_session_ = new_session;
  reset_how_ = how;
  reset_deadline_ = now + options_.timing.reset_hello_wait;
  command_.active = false;
  send_message(ConnectMsg{}, now);
}

void StreamSession::on_hello_msg(const HelloMsg& hello, TimePoint now) {
  if (session_id_ != 0 && hello.session_id == session_id_) {
    return;  // the answer to a repeated CONNECT
  }
  if (start_sent_) {
    std::optional<uint32_t> exact;
    if (hello.previous_session_id == session_id_) exact = hello.previous_done_index;
    controller_reset(hello.session_id,
                     reset_pending_ ? reset_how_
                                    : format("an unsolicited HELLO, session 0x%08X, reset cause %s",
                                             hello.session_id, reset_cause_name(hello.reset_cause)),
                     exact, now);
    return;
  }
  const bool again = session_id_ != 0;
  session_id_ = hello.session_id;
  hello_ = hello;
  observer_.on_hello(hello);
  if (again) {
    notice(Severity::kWarning, "reset",
           format("the controller restarted before the job began (new session 0x%08X, %s); "
                  "starting the handshake again",
                  hello.session_id, reset_cause_name(hello.reset_cause)));
  }
  if (hello.protocol_version != kProtocolVersion) {
    finish(ExitCode::kPortError,
           format("the controller speaks protocol version %u, this sealsend speaks version %u; "
                  "update the firmware or sealsend so they match. Nothing was sent.",
                  hello.protocol_version, kProtocolVersion),
           now);
    return;
  }
  const double controller_mm = hello.step_um / 1000.0;
  if (job_.step_mm) {
    const double file_um = *job_.step_mm * 1000.0;
    if (std::fabs(file_um - hello.step_um) > options_.step_tolerance_um) {
      finish(ExitCode::kUsageOrBadFile,
             format("step geometry mismatch: the codes file was made for %.4g mm per code "
                    "(header step_mm) but this controller moves %.4g mm per code (HELLO step_um "
                    "%u); every move would be %+.1f%% off. Nothing was sent. Regenerate the codes "
                    "with a %.4g mm step, or connect the machine the file was made for.",
                    *job_.step_mm, controller_mm, hello.step_um,
                    (controller_mm / *job_.step_mm - 1.0) * 100.0, controller_mm),
             now);
      return;
    }
  } else {
    notice(Severity::kWarning, "geometry",
           format("the codes file has no step_mm header (bare form): assuming it was made for "
                  "this controller's %.4g mm step",
                  controller_mm));
  }
  frame_codes_ = std::min<uint32_t>(hello.max_codes_per_frame, kMaxCodesPerFrame);
  if (hello.queue_capacity < 2 * frame_codes_) {
    frame_codes_ = std::max<uint32_t>(1, hello.queue_capacity / 2u);
  }
  max_frame_codes_ = frame_codes_;
  stats_.min_frame_codes = frame_codes_;
  low_water_ = std::max<uint32_t>(1, std::min<uint32_t>(frame_codes_, hello.queue_capacity / 4u));
  command_.active = false;
  phase_ = Phase::kQuerying;
  issue_command(GetStatusMsg{}, now, options_.timing.prejob_command_timeout);
}

void StreamSession::on_status_msg(const StatusMsg& status, TimePoint now) {
  if (!same_session(status.session_id, now)) return;
  last_status_ = status;
  observer_.on_status(status);
  state_ = status.state;
  hold_reason_ = status.hold_reason;
  const bool ours = command_.active && command_.type == MessageType::kGetStatus;
  if (ours) command_.active = false;

  switch (phase_) {
    case Phase::kQuerying:
      if (!ours) return;  // an unsolicited STATUS: ours follows
      if (status.state == ControllerState::kFault) {
        if (options_.clear_fault) {
          options_.clear_fault = false;
          notice(Severity::kWarning, "clear_fault",
                 format("the controller is in FAULT (%s); sending CLEAR_FAULT as asked",
                        fault_code_name(status.fault)));
          phase_ = Phase::kClearing;
          issue_command(ClearFaultMsg{}, now, options_.timing.prejob_command_timeout);
          return;
        }
        outcome_.fault = status.fault;
        outcome_.motors_off_confirmed = true;
        finish(ExitCode::kControllerFault,
               format("the controller is in FAULT (%s) before the job started; its motors are "
                      "off. Nothing was sent. Remove the cause, then run again with "
                      "--clear-fault.",
                      fault_code_name(status.fault)),
               now);
        return;
      }
      if (status.state == ControllerState::kIdle) {
        send_start(now);
        return;
      }
      if (start_sent_ && holds_our_job_untouched(status)) {
        notice(Severity::kWarning, "start_held",
               "the controller started the job, but its link watchdog held it before the "
               "answer to START reached us; nothing was executed: resuming it");
        start_job_acked(status.next_index, hello_ ? hello_->queue_capacity : 0u, now);  // queue empty
        if (status.state != ControllerState::kRunning) need_resume_ = true;
        return;
      }
      if (!options_.abort_stale_job) {
        finish(ExitCode::kPortError,
               format("the controller is busy with another job (state %s, done %u of %u)",
                      controller_state_name(status.state), status.done_index, status.end_index),
               now);
        return;
      }
      notice(Severity::kWarning, "stale_job",
             format("the controller still held a job from an earlier run (state %s, codes below "
                    "%u of %u executed); sending ABORT before the new START",
                    controller_state_name(status.state), status.done_index, status.end_index));
      phase_ = Phase::kClearing;
      issue_command(AbortMsg{}, now, options_.timing.prejob_command_timeout);
      return;
    case Phase::kStreaming:
      if (status.end_index == end_) note_indices(status.next_index, status.done_index, now);
      if (status.state == ControllerState::kFault) {
        fault(status.fault, "", now);
        return;
      }
      if (done_ >= end_ || status.state == ControllerState::kIdle) {
        decide_finished_job(now);
        return;
      }
      if ((status.state == ControllerState::kHold || status.state == ControllerState::kStopping) &&
          status.hold_reason == HoldReason::kLinkLost && !want_paused_ && !need_resume_) {
        need_resume_ = true;
        notice(Severity::kWarning, "hold",
               format("the controller stopped and holds at code %u: its link watchdog heard "
                      "nothing; sending RESUME",
                      status.done_index));
      }
      return;
    case Phase::kFinishing:
      if (status.end_index == end_) note_indices(status.next_index, status.done_index, now);
      decide_finished_job(now);
      return;
    case Phase::kAborting:
      if (motors_off(status.state) && start_sent_) {
        outcome_.motors_off_confirmed = true;
        if (status.state == ControllerState::kFault) outcome_.fault = status.fault;
        finish(abort_code_,
               abort_message_ + format("; motors off confirmed (controller %s)",
                                       controller_state_name(status.state)),
               now);
      }
      return;
    default:
      return;
  }
}

void StreamSession::on_ack_msg(const AckMsg& ack, TimePoint now) {
  if (!same_session(ack.session_id, now)) return;
  SentFrame& frame = sent_[ack.acked_seq];
  if (frame.valid && !frame.answered && !frame.retransmitted) {
    rtt_.add_sample(duration_cast<Duration>(now - frame.sent));
  }
  if (frame.valid) frame.answered = true;
  state_ = ack.state;
  // Indices first: an ABORT's ACK carries the exact index the motors stopped at.
  if (job_started_ && frame.valid && frame.in_job) {
    note_indices(ack.next_index, ack.done_index, now);
  }
  if (command_.active && ack.acked_seq == command_.seq && frame.valid &&
      frame.type == command_.type && answered_by_ack(command_.type)) {
    on_command_acked(ack, now);
    if (phase_ == Phase::kFinished) return;
  }
  if (!job_started_ || !frame.valid || !frame.in_job) return;  // answers from before the job
  if (phase_ != Phase::kStreaming && phase_ != Phase::kFinishing) return;

  const uint64_t window = static_cast<uint64_t>(ack.next_index) + ack.credit;
  window_end_ = static_cast<uint32_t>(std::min<uint64_t>(window, end_));
  window_time_ = now;
  if (frame.generation == generation_) {
    rewind_pending_ = false;
    if (frame.type == MessageType::kCodes && ack.next_index >= frame.first_index &&
        ack.next_index < frame.end_index) {
      rewind("the controller queued only part of a CODES frame", now);
    }
  }
  if (phase_ != Phase::kStreaming) return;
  if (ack.state == ControllerState::kFault || ack.state == ControllerState::kIdle ||
      done_ >= end_) {
    enter_finishing(now);
    return;
  }
  if ((ack.state == ControllerState::kHold || ack.state == ControllerState::kStopping) &&
      !want_paused_ && !paused_confirmed_ && !command_.active && !need_resume_) {
    need_resume_ = true;
    notice(Severity::kWarning, "hold",
           format("the controller holds at code %u without a pause from us (its link watchdog); "
                  "sending RESUME",
                  done_));
  }
}

void StreamSession::on_command_acked(const AckMsg& ack, TimePoint now) {
  const MessageType type = command_.type;
  const int reissues = command_.reissues;
  const Duration window = command_.window;
  command_.active = false;
  // Sends the command again with a fresh seq: the controller took the first as a repeat of an
  // earlier command with the same (type, seq) -- possible across runs -- and did nothing.
  auto reissue = [&](auto message, const char* what) {
    if (reissues >= 3) {
      start_abort(ExitCode::kPortError,
                  format("the controller acknowledged %s three times without acting on it "
                         "(state %s)",
                         what, controller_state_name(ack.state)),
                  now);
      return;
    }
    notice(Severity::kWarning, "reissue",
           format("%s acknowledged but the controller is %s; sending it again with a new seq",
                  what, controller_state_name(ack.state)));
    issue_command(message, now, window);  // a fresh window: the ACK shows the link works
    command_.reissues = reissues + 1;
  };
  switch (type) {
    case MessageType::kStart:
      if (ack.next_index == job_.first_index && ack.done_index == job_.first_index) {
        if (ack.state == ControllerState::kRunning) {
          start_job_acked(ack.next_index, ack.credit, now);
          return;
        }
        if (ack.state == ControllerState::kHold || ack.state == ControllerState::kStopping) {
          // A repeat of our START, answered after the controller's watchdog held a job: ours if
          // its first START's answer was lost. STATUS (with end_index) tells.
          phase_ = Phase::kQuerying;
          issue_command(GetStatusMsg{}, now, options_.timing.prejob_command_timeout);
          return;
        }
      }
      reissue(StartMsg{job_.first_index, end_}, "START");
      return;
    case MessageType::kPause:
      if (ack.state == ControllerState::kStopping || ack.state == ControllerState::kHold) {
        paused_confirmed_ = true;
        need_resume_ = false;
        notice(Severity::kInfo, "pause",
               format("paused: the controller stops and holds (codes below %u executed)",
                      ack.done_index));
      } else if (ack.state == ControllerState::kRunning) {
        reissue(PauseMsg{}, "PAUSE");
      } else {
        enter_finishing(now);
      }
      return;
    case MessageType::kResume:
      if (ack.state == ControllerState::kRunning) {
        paused_confirmed_ = false;
        need_resume_ = false;
        notice(Severity::kInfo, "resume", "resumed: the controller runs again");
      } else if (ack.state == ControllerState::kHold || ack.state == ControllerState::kStopping) {
        reissue(ResumeMsg{}, "RESUME");
      } else {
        enter_finishing(now);
      }
      return;
    case MessageType::kAbort:
      if (!motors_off(ack.state)) {
        reissue(AbortMsg{}, "ABORT");
        return;
      }
      if (phase_ == Phase::kAborting) {
        outcome_.motors_off_confirmed = true;
        finish(abort_code_,
               abort_message_ + format("; motors off confirmed (controller %s)",
                                       controller_state_name(ack.state)),
               now);
      } else if (phase_ == Phase::kClearing) {
        if (ack.state == ControllerState::kFault) {
          phase_ = Phase::kQuerying;
          issue_command(GetStatusMsg{}, now, options_.timing.prejob_command_timeout);
        } else {
          send_start(now);
        }
      }
      return;
    case MessageType::kClearFault:
      if (ack.state == ControllerState::kIdle) {
        notice(Severity::kInfo, "clear_fault", "fault cleared; the controller is idle");
        send_start(now);
      } else {
        phase_ = Phase::kQuerying;
        issue_command(GetStatusMsg{}, now, options_.timing.prejob_command_timeout);
      }
      return;
    default:
      return;
  }
}

void StreamSession::on_command_refused(const NakMsg& nak, TimePoint now) {
  const MessageType type = command_.type;
  command_.active = false;
  const char* name = message_type_name(static_cast<uint8_t>(type));
  if (nak.reason == NakReason::kBadState) {
    switch (type) {
      case MessageType::kStart:
        if (++start_refusals_ > 2) break;
        notice(Severity::kWarning, "start_refused",
               "the controller refused START (not idle); asking for its state again");
        phase_ = Phase::kQuerying;
        start_sent_ = false;
        issue_command(GetStatusMsg{}, now, options_.timing.prejob_command_timeout);
        return;
      case MessageType::kPause:
      case MessageType::kResume:
        enter_finishing(now);  // the job is no longer running: find out why
        return;
      case MessageType::kClearFault:
        finish(ExitCode::kControllerFault,
               "the controller refused CLEAR_FAULT: the fault's cause (e.g. the e-stop) is still "
               "active; its motors are off. Remove the cause and run again.",
               now);
        return;
      default:
        break;
    }
  }
  const std::string message =
      format("the controller refused %s (%s): host and firmware disagree about the protocol", name,
             nak_reason_name(nak.reason));
  if (job_started_) {
    start_abort(ExitCode::kPortError, message, now);
  } else {
    finish(ExitCode::kPortError, message + ". Nothing was executed.", now);
  }
}

void StreamSession::on_nak_msg(const NakMsg& nak, TimePoint now) {
  if (!same_session(nak.session_id, now)) return;
  const auto reason = static_cast<uint8_t>(nak.reason);
  if (reason < stats_.naks.size()) ++stats_.naks[reason];
  quality(false);
  SentFrame& frame = sent_[nak.rejected_seq];
  const bool corrupt = nak.reason == NakReason::kCorruptFrame;
  if (!corrupt && frame.valid) frame.answered = true;
  if (command_.active) {
    if (corrupt) {
      retransmit_command(now);  // idempotent; maybe it was the command that arrived broken
    } else if (nak.rejected_seq == command_.seq && frame.valid && frame.type == command_.type) {
      on_command_refused(nak, now);
      return;
    }
  }
  if (!job_started_ || phase_ != Phase::kStreaming) return;
  note_indices(nak.next_index, done_, now);
  const bool current = frame.valid && frame.generation == generation_;
  switch (nak.reason) {
    case NakReason::kGap:
    case NakReason::kQueueFull:
      if (!corrupt && current && frame.type == MessageType::kCodes) {
        if (nak.reason == NakReason::kQueueFull) {
          window_end_ = acked_next_;
          window_time_ = now;
        }
        rewind(nak.reason == NakReason::kGap ? "NAK(GAP)" : "NAK(QUEUE_FULL)", now);
      } else {
        ++stats_.stale_answers;
      }
      return;
    case NakReason::kCorruptFrame:
      if (next_to_send_ > acked_next_ && !rewind_pending_) {
        rewind("NAK(CORRUPT_FRAME)", now);
      } else {
        ++stats_.stale_answers;
      }
      return;
    case NakReason::kBadState:
      if (frame.valid && frame.in_job) enter_finishing(now);
      return;
    default:
      if (frame.valid && frame.in_job) {
        start_abort(ExitCode::kPortError,
                    format("the controller refused a %s frame (%s): host and firmware disagree "
                           "about the protocol",
                           message_type_name(static_cast<uint8_t>(frame.type)),
                           nak_reason_name(nak.reason)),
                    now);
      }
      return;
  }
}

// --- the job ----------------------------------------------------------------------------------

// The job the controller holds is the one our START asked for, and nothing of it has been queued
// or executed: taking it over is the same as starting it again.
bool StreamSession::holds_our_job_untouched(const StatusMsg& status) const {
  return (status.state == ControllerState::kRunning || status.state == ControllerState::kStopping ||
          status.state == ControllerState::kHold) &&
         status.end_index == end_ && status.next_index == job_.first_index &&
         status.done_index == job_.first_index && status.queue_used == 0;
}

void StreamSession::start_job_acked(uint32_t next_index, uint32_t credit, TimePoint now) {
  job_started_ = true;
  outcome_.job_started = true;
  phase_ = Phase::kStreaming;
  acked_next_ = done_ = next_to_send_ = high_sent_ = job_.first_index;
  const uint64_t window = static_cast<uint64_t>(next_index) + credit;
  window_end_ = static_cast<uint32_t>(std::min<uint64_t>(window, end_));
  window_time_ = now;
  rate_time_ = now;
  rate_done_ = done_;
  notice(Severity::kInfo, "start",
         format("job started: codes %u..%u (%u codes), controller queue %u, %u codes per frame",
                job_.first_index, end_ - 1, end_ - job_.first_index,
                hello_ ? hello_->queue_capacity : 0u, frame_codes_));
}

void StreamSession::note_indices(uint32_t next_index, uint32_t done_index, TimePoint now) {
  if (next_index > acked_next_) {
    acked_next_ = next_index;
    rtt_.clear_back_off();
  }
  while (!in_flight_.empty() && in_flight_.front().end_index <= acked_next_) {
    in_flight_.pop_front();
    record_frame_fate(true);
  }
  if (next_to_send_ < acked_next_) next_to_send_ = acked_next_;
  if (done_index > done_) {
    const Duration dt = duration_cast<Duration>(now - rate_time_);
    if (dt >= milliseconds(50)) {
      const double instant = (done_index - rate_done_) / seconds_of(dt);
      rate_cps_ = rate_cps_ > 0 ? 0.7 * rate_cps_ + 0.3 * instant : instant;
      rate_time_ = now;
      rate_done_ = done_index;
    }
    done_ = done_index;
  }
}

void StreamSession::rewind(const char* why, TimePoint /*now*/) {
  if (next_to_send_ == acked_next_ && in_flight_.empty()) return;
  ++stats_.rewinds;
  ++generation_;
  rewind_pending_ = true;
  const uint32_t from = next_to_send_;
  next_to_send_ = acked_next_;
  if (!in_flight_.empty()) record_frame_fate(false);  // the first one was lost; the rest follow it
  in_flight_.clear();
  notice(Severity::kDebug, "retransmit",
         format("%s: sending again from code %u (had sent up to %u)", why, acked_next_, from));
}

// Shrinks CODES frames while many are lost (a noisy line loses long frames far more often) and
// grows them back when the line is clean, where long frames cost the fewest bytes per code.
void StreamSession::record_frame_fate(bool delivered) {
  frame_loss_ = 0.8 * frame_loss_ + (delivered ? 0.0 : 0.2);
  if (++frames_since_resize_ < 6) return;
  constexpr uint32_t kSmallestFrame = 24;
  if (frame_loss_ > 0.3 && frame_codes_ > kSmallestFrame) {
    frame_codes_ = std::max(kSmallestFrame, frame_codes_ / 2);
  } else if (frame_loss_ < 0.08 && frame_codes_ < max_frame_codes_) {
    frame_codes_ = std::min(max_frame_codes_, frame_codes_ * 2);
  } else {
    return;
  }
  frames_since_resize_ = 0;
  stats_.min_frame_codes = std::min(stats_.min_frame_codes, frame_codes_);
  notice(Severity::kDebug, "frame_size",
         format("%.0f%% of recent CODES frames lost: now %u codes per frame", frame_loss_ * 100.0,
                frame_codes_));
}

bool StreamSession::send_codes_frame(TimePoint now) {
  if (next_to_send_ >= end_) return false;
  if (in_flight_.size() >= options_.max_frames_in_flight) return false;
  const uint32_t available = window_end_ > next_to_send_ ? window_end_ - next_to_send_ : 0;
  if (available == 0) return false;
  const uint32_t wanted = std::min(frame_codes_, end_ - next_to_send_);
  const uint32_t queued_estimate = next_to_send_ - std::min(done_, next_to_send_);
  // Full frames keep the overhead low; a partial one goes out only when the queue runs low.
  if (available < wanted && queued_estimate >= low_water_) return false;
  const uint32_t count = std::min(wanted, available);
  CodesMsg message{};
  message.first_index = next_to_send_;
  message.count = 0;
  for (uint32_t i = 0; i < count; ++i) message.push(job_.codes[next_to_send_ + i]);
  const uint8_t seq = send_message(message, now);
  sent_[seq].first_index = next_to_send_;
  sent_[seq].end_index = next_to_send_ + count;
  in_flight_.push_back(InFlight{seq, next_to_send_, next_to_send_ + count, now});
  if (next_to_send_ < high_sent_) {
    ++stats_.code_frames_retransmitted;
    stats_.codes_retransmitted += std::min(high_sent_, next_to_send_ + count) - next_to_send_;
  }
  stats_.codes_sent += count;
  next_to_send_ += count;
  high_sent_ = std::max(high_sent_, next_to_send_);
  stats_.max_in_flight_codes = std::max(stats_.max_in_flight_codes, next_to_send_ - acked_next_);
  return true;
}

void StreamSession::pump(TimePoint now) {
  if (phase_ == Phase::kStreaming) {
    if (!command_.active) {
      if (want_paused_ && !paused_confirmed_) {
        issue_command(PauseMsg{}, now, options_.timing.command_timeout);
      } else if (!want_paused_ && (paused_confirmed_ || need_resume_)) {
        issue_command(ResumeMsg{}, now, options_.timing.resume_timeout);
      }
    }
    while (send_codes_frame(now)) {
    }
    if (now >= heartbeat_deadline()) {
      send_message(HeartbeatMsg{}, now);
      ++stats_.heartbeats;
    }
  }
  report_progress();
}

void StreamSession::enter_finishing(TimePoint now) {
  if (phase_ == Phase::kFinishing || phase_ == Phase::kFinished) return;
  phase_ = Phase::kFinishing;
  command_.active = false;
  issue_command(GetStatusMsg{}, now, options_.timing.final_status_timeout);
}

void StreamSession::decide_finished_job(TimePoint now) {
  if (done_ >= end_) {
    outcome_.motors_off_confirmed = state_ && motors_off(*state_);
    finish(ExitCode::kDone,
           format("job done: codes %u..%u executed (%u codes)", job_.first_index, end_ - 1,
                  end_ - job_.first_index),
           now);
    return;
  }
  if (state_ == ControllerState::kFault) {
    fault(last_status_ && last_status_->state == ControllerState::kFault ? last_status_->fault
                                                                         : FaultCode::kNone,
          "", now);
    return;
  }
  outcome_.motors_off_confirmed = state_ && motors_off(*state_);
  finish(ExitCode::kControllerFault,
         format("the controller left the job without a fault (state %s) after executing the "
                "codes below %u of %u. %s",
                state_name(state_), done_, end_, resume_hint().c_str()),
         now);
}

// --- timers -----------------------------------------------------------------------------------

void StreamSession::begin(TimePoint now) {
  if (phase_ != Phase::kNotStarted) return;
  phase_ = Phase::kConnecting;
  static constexpr uint8_t kFlush[1] = {kFrameDelimiter};
  writer_.write(kFlush);
  stats_.tx_bytes += 1;
  last_tx_ = now;
  last_rx_ = now;
  connect_deadline_ = now + options_.timing.connect_timeout;
  next_probe_ = now + options_.timing.connect_probe_after;
  report_progress();
}

void StreamSession::service(TimePoint now) {
  if (phase_ == Phase::kNotStarted || phase_ == Phase::kFinished) return;
  if (reset_pending_) {
    if (now >= reset_deadline_) {
      controller_reset(reset_session_,
                       reset_how_ + "; no HELLO from the new session within " +
                           format("%.1f s", seconds_of(options_.timing.reset_hello_wait)),
                       std::nullopt, now);
    }
    return;
  }
  if (phase_ == Phase::kConnecting) {
    if (now >= connect_deadline_) {
      finish(ExitCode::kPortError,
             format("no controller answered: no HELLO within %.1f s of opening the port, "
                    "CONNECT included. Is the controller powered and flashed, is this its port, "
                    "is the baud rate right (--baud)?",
                    seconds_of(options_.timing.connect_timeout)),
             now);
      return;
    }
    if (now >= next_probe_) {
      send_message(ConnectMsg{}, now);
      next_probe_ = now + options_.timing.connect_probe_interval;
    }
  }
  if (command_.active && now >= command_.give_up) {
    on_command_timeout(now);
  } else if (command_.active && now >= command_.deadline) {
    rtt_.back_off();
    retransmit_command(now);
  }
  if (phase_ == Phase::kFinished) return;
  if (phase_ == Phase::kStreaming && now - last_rx_ >= options_.timing.link_timeout) {
    start_abort(ExitCode::kLinkLost,
                format("link lost: no valid frame from the controller for %.1f s",
                       seconds_of(options_.timing.link_timeout)),
                now);
    return;
  }
  if (phase_ == Phase::kStreaming && now >= rto_deadline()) {
    ++stats_.timeouts;
    quality(false);
    rtt_.back_off();
    rewind("retransmission timeout", now);
  }
  pump(now);
}

void StreamSession::on_command_timeout(TimePoint now) {
  const char* name = message_type_name(static_cast<uint8_t>(command_.type));
  command_.active = false;
  switch (phase_) {
    case Phase::kQuerying:
    case Phase::kClearing:
      finish(ExitCode::kPortError,
             format("the controller stopped answering (%s unanswered) before the job started; "
                    "nothing was executed",
                    name),
             now);
      return;
    case Phase::kStarting:
    case Phase::kStreaming:
      start_abort(ExitCode::kLinkLost, format("link lost: %s was never answered", name), now);
      return;
    case Phase::kFinishing:
      decide_finished_job(now);
      return;
    case Phase::kAborting:
      finish(abort_code_ == ExitCode::kAborted ? ExitCode::kLinkLost : abort_code_,
             abort_message_ +
                 "; ABORT was NOT confirmed: the controller's link watchdog stops the motors by "
                 "itself within a second, but check the robot and use the e-stop if it moves",
             now);
      return;
    default:
      return;
  }
}

TimePoint StreamSession::rto_deadline() const {
  if (in_flight_.empty()) return TimePoint::max();
  return in_flight_.front().sent + rtt_.rto();
}

TimePoint StreamSession::heartbeat_deadline() const {
  TimePoint deadline = last_tx_ + options_.timing.heartbeat_interval;
  // Ask for credit early when the measured execution rate says a full frame's room is free.
  if (phase_ == Phase::kStreaming && state_ == ControllerState::kRunning && !want_paused_ &&
      next_to_send_ < end_ && rate_cps_ > 0.0) {
    const uint32_t available = window_end_ > next_to_send_ ? window_end_ - next_to_send_ : 0;
    const uint32_t wanted = std::min(frame_codes_, end_ - next_to_send_);
    if (available < wanted) {
      const auto wait = Duration(static_cast<int64_t>((wanted - available) / rate_cps_ * 1e6));
      const TimePoint predicted = window_time_ + wait;
      const TimePoint earliest =
          last_tx_ + std::max(options_.timing.min_poll_interval, rtt_.srtt());
      deadline = std::min(deadline, std::max(predicted, earliest));
    }
  }
  return deadline;
}

TimePoint StreamSession::next_deadline() const {
  TimePoint t = TimePoint::max();
  if (reset_pending_ && phase_ != Phase::kFinished) return reset_deadline_;
  switch (phase_) {
    case Phase::kNotStarted:
    case Phase::kFinished:
      return t;
    case Phase::kConnecting:
      t = std::min(connect_deadline_, next_probe_);
      break;
    case Phase::kStreaming:
      t = std::min({last_rx_ + options_.timing.link_timeout, rto_deadline(), heartbeat_deadline()});
      break;
    default:
      break;
  }
  if (command_.active) t = std::min({t, command_.deadline, command_.give_up});
  return t;
}

// --- user requests ----------------------------------------------------------------------------

void StreamSession::request_pause(TimePoint now) {
  if (phase_ == Phase::kFinished || want_paused_) return;
  want_paused_ = true;
  notice(Severity::kInfo, "pause_requested", "pause requested");
  pump(now);
}

void StreamSession::request_resume(TimePoint now) {
  if (phase_ == Phase::kFinished || !want_paused_) return;
  want_paused_ = false;
  notice(Severity::kInfo, "resume_requested", "resume requested");
  pump(now);
}

void StreamSession::toggle_pause(TimePoint now) {
  if (want_paused_) {
    request_resume(now);
  } else {
    request_pause(now);
  }
}

void StreamSession::request_abort(TimePoint now) {
  if (phase_ == Phase::kFinished) return;
  ++abort_requests_;
  if (phase_ == Phase::kAborting) {
    if (abort_requests_ > 1 && abort_code_ == ExitCode::kAborted) {
      finish(ExitCode::kAborted,
             abort_message_ + "; gave up waiting after a second interrupt: motors off NOT "
                              "confirmed, check the robot and use the e-stop if it moves",
             now);
    }
    return;
  }
  start_abort(ExitCode::kAborted, "aborted by the user", now);
}

void StreamSession::on_port_failed(const std::string& reason, TimePoint now) {
  if (phase_ == Phase::kFinished) return;
  if (!start_sent_) {
    finish(ExitCode::kPortError, "port error: " + reason, now);
    return;
  }
  finish(phase_ == Phase::kAborting && abort_code_ != ExitCode::kAborted ? abort_code_
                                                                        : ExitCode::kLinkLost,
         format("the port failed during the job (%s) after the codes below %u executed; the "
                "controller's link watchdog stops the motors by itself. %s",
                reason.c_str(), done_, resume_hint().c_str()),
         now);
}

void StreamSession::start_abort(ExitCode code, const std::string& message, TimePoint now) {
  if (phase_ == Phase::kFinished || phase_ == Phase::kAborting) return;
  if (!start_sent_) {
    outcome_.motors_off_confirmed = state_ && motors_off(*state_);
    finish(code, message + " (before any job started)", now);
    return;
  }
  phase_ = Phase::kAborting;
  abort_code_ = code;
  abort_message_ = message;
  command_.active = false;
  const Duration bound = code == ExitCode::kLinkLost
                             ? std::min<Duration>(options_.timing.abort_timeout, milliseconds(1000))
                             : options_.timing.abort_timeout;
  issue_command(AbortMsg{}, now, bound);
}

void StreamSession::controller_reset(uint32_t new_session, const std::string& how,
                                     std::optional<uint32_t> exact_done, TimePoint now) {
  reset_pending_ = false;
  outcome_.new_session_id = new_session;
  outcome_.motors_off_confirmed = false;
  std::string text = format(
      "the controller reset during the job (%s): it lost its queue and its position, its motors "
      "are off. ",
      how.c_str());
  if (exact_done && *exact_done >= done_ && *exact_done <= end_) {
    done_ = *exact_done;
    outcome_.done_index_exact = true;
    text += format("Its restart report says codes below %u were executed. ", done_);
  } else if (acked_next_ > done_) {
    text += format("Codes below %u are known executed; codes %u..%u had reached it and may "
                   "have run before the reset. ",
                   done_, done_, acked_next_ - 1);
  } else {
    text += format("Codes below %u are known executed. ", done_);
  }
  finish(ExitCode::kControllerReset, text + resume_hint(), now);
}

void StreamSession::fault(FaultCode fault_code, const std::string& context, TimePoint now) {
  outcome_.fault = fault_code;
  outcome_.motors_off_confirmed = true;
  finish(ExitCode::kControllerFault,
         format("controller FAULT: %s%s; its motors are off and the fault is latched. Codes "
                "below %u executed. Remove the cause, then continue with --clear-fault. %s",
                fault_code_name(fault_code), context.c_str(), done_, resume_hint().c_str()),
         now);
}

std::string StreamSession::resume_hint() const {
  if (!job_started_) return "";
  return format("Put the robot back at the start of code %u and resume with --resume-from %u.",
                done_, done_);
}

void StreamSession::finish(ExitCode code, const std::string& message, TimePoint /*now*/) {
  if (phase_ == Phase::kFinished) return;
  phase_ = Phase::kFinished;
  command_.active = false;
  outcome_.code = code;
  outcome_.message = message;
  outcome_.done_index = done_;
  outcome_.acked_index = acked_next_;
  outcome_.job_started = job_started_;
  report_progress();
  observer_.on_finished(outcome_);
}

// --- reporting --------------------------------------------------------------------------------

Progress StreamSession::progress() const {
  Progress p;
  p.phase = phase_;
  p.first_index = job_.first_index;
  p.end_index = end_;
  p.done_index = done_;
  p.acked_index = acked_next_;
  p.sent_index = next_to_send_;
  p.state = state_;
  p.hold_reason = hold_reason_;
  p.paused = want_paused_;
  p.link_quality = quality_;
  p.srtt = rtt_.srtt();
  p.codes_per_second = rate_cps_;
  return p;
}

void StreamSession::report_progress() {
  if (done_ == last_reported_done_ && acked_next_ == last_reported_acked_ &&
      state_ == last_reported_state_ && want_paused_ == last_reported_paused_) {
    return;
  }
  last_reported_done_ = done_;
  last_reported_acked_ = acked_next_;
  last_reported_state_ = state_;
  last_reported_paused_ = want_paused_;
  observer_.on_progress(progress());
}

void StreamSession::notice(Severity severity, const char* kind, const std::string& text) {
  observer_.on_notice(severity, kind, text);
}

void StreamSession::quality(bool good) { quality_ = 0.95 * quality_ + (good ? 0.05 : 0.0); }

}  // namespace autoseal::sender
