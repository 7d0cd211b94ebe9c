// The session's ears (session.h): it decodes the controller's frames and routes each HELLO, ACK,
// NAK and STATUS to the part it concerns -- the handshake before the job, the code stream during
// it, the command channel for the command waiting -- and notices a reset by the session id. The
// session's lifecycle, timers and endings are in session.cpp.
#include <string>

#include "autoseal/sender/session.h"
#include "autoseal/sender/text_format.h"

namespace autoseal::sender {

namespace {

using Kind = HandshakeStep::Kind;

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

}  // namespace

// --- receiving --------------------------------------------------------------------------------

void StreamSession::receive_byte(uint8_t byte, TimePoint now) {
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
    handle_invalid(frame_problem(status));
  }
  rx_raw_.clear();
}

void StreamSession::handle_invalid(const char* problem) {
  ++stats_.invalid_frames;
  quality(false);
  observer_.on_invalid_frame(problem, rx_raw_);
}

void StreamSession::handle_frame(uint8_t type, const uint8_t* body, size_t size, TimePoint now) {
  // Decodes the body as `Message`; a valid one counts as heard from the controller and goes on.
  auto route = [&]<typename Message>(Message message, const char* problem,
                                     void (StreamSession::*handler)(const Message&, TimePoint)) {
    if (decode_message(type, body, size, &message) != DecodeResult::kOk) return handle_invalid(problem);
    last_rx_ = now;
    ++stats_.rx_frames;
    ++stats_.rx_by_type[type & 0x0F];
    quality(true);
    (this->*handler)(message, now);
  };
  switch (static_cast<MessageType>(type)) {
    case MessageType::kHello: return route(HelloMsg{}, "bad HELLO body", &StreamSession::on_hello_msg);
    case MessageType::kAck: return route(AckMsg{}, "bad ACK body", &StreamSession::on_ack_msg);
    case MessageType::kNak: return route(NakMsg{}, "bad NAK body", &StreamSession::on_nak_msg);
    case MessageType::kStatus: return route(StatusMsg{}, "bad STATUS body", &StreamSession::on_status_msg);
    default:
      return handle_invalid(is_host_message(type) ? "a host message type from the controller"
                                                  : "unknown message type");
  }
}

bool StreamSession::same_session(uint32_t session_id, TimePoint now) {
  const uint32_t ours = handshake_.session_id();
  if (ours == 0) return false;  // nothing is known before HELLO
  if (session_id == ours) return true;
  if (handshake_.start_sent()) {
    suspect_reset(session_id,
                  format("a frame carried session id 0x%08X instead of 0x%08X", session_id, ours), now);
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
  commands_.drop();
  link_.send(ConnectMsg{}, now);
}

void StreamSession::on_hello_msg(const HelloMsg& hello, TimePoint now) {
  const uint32_t ours = handshake_.session_id();
  if (ours != 0 && hello.session_id == ours) return;  // the answer to a repeated CONNECT
  if (handshake_.start_sent()) {
    std::optional<uint32_t> exact;
    if (hello.previous_session_id == ours) exact = hello.previous_done_index;
    controller_reset(hello.session_id,
                     reset_pending_ ? reset_how_
                                    : format("an unsolicited HELLO, session 0x%08X, reset cause %s",
                                             hello.session_id, reset_cause_name(hello.reset_cause)),
                     exact, now);
    return;
  }
  const HandshakeStep step = handshake_.on_hello(hello, now);
  if (step.kind == Kind::kConnected) {
    stream_.fit_frames(hello);
  } else {
    follow(step, now);
  }
}

void StreamSession::on_status_msg(const StatusMsg& status, TimePoint now) {
  if (!same_session(status.session_id, now)) return;
  last_status_ = status;
  observer_.on_status(status);
  state_ = status.state;
  // Why the job holds. In IDLE a STATUS may still say "link lost" for a travel move the link
  // watchdog stopped before this job: not a hold of the job, which a later ACK(HOLD) could be
  // taken for (and RESUMEd, over the operator's feed hold).
  const bool holding =
      status.state == ControllerState::kHold || status.state == ControllerState::kStopping;
  hold_reason_ = holding ? status.hold_reason : HoldReason::kNone;
  const bool ours = commands_.waiting_for(MessageType::kGetStatus);
  if (ours) commands_.drop();
  const uint32_t end = stream_.end_index();

  switch (phase_) {
    case Phase::kQuerying:
      if (ours) follow(handshake_.on_status(status, now), now);  // else unsolicited: ours follows
      return;
    case Phase::kStreaming:
      if (status.end_index == end) stream_.note_indices(status.next_index, status.done_index, now);
      if (status.state == ControllerState::kFault) {
        finish(verdict_.fault(status.fault, status.internal_fault, "", stream_.tally(),
                              status.fault_detail));
        return;
      }
      if (stream_.done_index() >= end || status.state == ControllerState::kIdle) {
        decide_finished_job(now);
        return;
      }
      if ((status.state == ControllerState::kHold || status.state == ControllerState::kStopping) &&
          status.hold_reason == HoldReason::kOperator) {
        // The board's feed hold: the operator resumes it there (cycle start), or with r here.
        need_resume_ = false;
        if (!operator_hold_) {
          operator_hold_ = true;
          notice(Severity::kWarning, "operator_hold",
                 format("feed hold on the board: the controller holds at code %u; press cycle "
                        "start on the board (or r) to continue, q to abort",
                        status.done_index));
        }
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
      if (status.end_index == end) stream_.note_indices(status.next_index, status.done_index, now);
      decide_finished_job(now);
      return;
    case Phase::kAborting:
      if (motors_off(status.state) && handshake_.start_sent()) {
        finish(verdict_.abort_confirmed(status.state, status.state == ControllerState::kFault
                                                          ? std::optional<FaultCode>(status.fault)
                                                          : std::nullopt));
      }
      return;
    default:
      return;
  }
}

void StreamSession::on_ack_msg(const AckMsg& ack, TimePoint now) {
  if (!same_session(ack.session_id, now)) return;
  const SentFrame& frame = link_.frame(ack.acked_seq);
  link_.note_acked(ack.acked_seq, now, rtt_);
  state_ = ack.state;
  const bool of_job = stream_.started() && frame.valid && frame.in_job;
  // Indices first: an ABORT's ACK carries the exact index the motors stopped at.
  if (of_job) stream_.note_indices(ack.next_index, ack.done_index, now);
  if (commands_.take_ack(ack)) {
    on_command_acked(ack, now);
    if (phase_ == Phase::kFinished) return;
  }
  if (!of_job) return;  // answers from before the job
  if (phase_ != Phase::kStreaming && phase_ != Phase::kFinishing) return;
  stream_.on_ack(ack, frame, now);
  if (phase_ != Phase::kStreaming) return;
  if (ack.state == ControllerState::kFault || ack.state == ControllerState::kIdle ||
      stream_.done_index() >= stream_.end_index()) {
    enter_finishing(now);
    return;
  }
  if (ack.state == ControllerState::kRunning) {
    if (operator_hold_) notice(Severity::kInfo, "resume", "resumed: the controller runs again");
    operator_hold_ = false;
    hold_reason_ = HoldReason::kNone;
    if (paused_confirmed_ && !commands_.active()) {
      // Our pause was lifted on the board (cycle start): follow it.
      want_paused_ = false;
      paused_confirmed_ = false;
      notice(Severity::kInfo, "resume", "resumed with the board's cycle start button");
    }
    return;
  }
  if ((ack.state == ControllerState::kHold || ack.state == ControllerState::kStopping) &&
      !want_paused_ && !paused_confirmed_ && !commands_.active() && !need_resume_ &&
      !operator_hold_) {
    if (hold_reason_ == HoldReason::kLinkLost) {
      need_resume_ = true;
      notice(Severity::kWarning, "hold",
             format("the controller holds at code %u without a pause from us (its link "
                    "watchdog); sending RESUME",
                    stream_.done_index()));
    } else {
      // A hold we did not ask for: its watchdog (RESUME) or the board's feed hold (wait). The
      // STATUS says which; nothing moves meanwhile, so it gets RESUME's long window.
      commands_.issue(GetStatusMsg{}, now, options_.timing.resume_timeout);
    }
  }
}

// Sends the command again with a fresh seq: the controller took the first as a repeat of an
// earlier command with the same (type, seq) -- possible across runs -- and did nothing.
template <typename Message>
void StreamSession::reissue(const Message& message, const char* what, ControllerState state,
                            TimePoint now) {
  if (commands_.reissues_used_up()) {
    start_abort(ExitCode::kPortError,
                format("the controller acknowledged %s three times without acting on it (state %s)",
                       what, controller_state_name(state)),
                now);
    return;
  }
  notice(Severity::kWarning, "reissue",
         format("%s acknowledged but the controller is %s; sending it again with a new seq", what,
                controller_state_name(state)));
  commands_.reissue(message, now);  // a fresh window: the ACK shows the link works
}

void StreamSession::on_command_acked(const AckMsg& ack, TimePoint now) {
  const bool holds = ack.state == ControllerState::kStopping || ack.state == ControllerState::kHold;
  switch (commands_.type()) {
    case MessageType::kStart: {
      const HandshakeStep step = handshake_.on_start_acked(ack, now);
      if (step.kind == Kind::kReissue) {
        reissue(handshake_.start_message(), "START", ack.state, now);
      } else {
        follow(step, now);
      }
      return;
    }
    case MessageType::kPause:
      if (holds) {
        paused_confirmed_ = true;
        need_resume_ = false;
        notice(Severity::kInfo, "pause",
               format("paused: the controller stops and holds (codes below %u executed)",
                      ack.done_index));
      } else if (ack.state == ControllerState::kRunning) {
        reissue(PauseMsg{}, "PAUSE", ack.state, now);
      } else {
        enter_finishing(now);
      }
      return;
    case MessageType::kResume:
      if (ack.state == ControllerState::kRunning) {
        paused_confirmed_ = false;
        need_resume_ = false;
        notice(Severity::kInfo, "resume", "resumed: the controller runs again");
      } else if (holds) {
        reissue(ResumeMsg{}, "RESUME", ack.state, now);
      } else {
        enter_finishing(now);
      }
      return;
    case MessageType::kAbort:
      if (!motors_off(ack.state)) {
        reissue(AbortMsg{}, "ABORT", ack.state, now);
      } else if (phase_ == Phase::kAborting) {
        finish(verdict_.abort_confirmed(ack.state, std::nullopt));
      } else if (phase_ == Phase::kClearing) {
        follow(handshake_.on_stale_job_aborted(ack, now), now);
      }
      return;
    case MessageType::kClearFault:
      follow(handshake_.on_clear_fault_acked(ack, now), now);
      return;
    default:
      return;
  }
}

void StreamSession::on_command_refused(const NakMsg& nak, TimePoint now) {
  const MessageType type = commands_.type();
  const HandshakeStep step = handshake_.on_refused(type, nak, now);
  if (step.kind != Kind::kNotMine) {
    follow(step, now);
    return;
  }
  if (nak.reason == NakReason::kBadState &&
      (type == MessageType::kPause || type == MessageType::kResume)) {
    enter_finishing(now);  // the job is no longer running: find out why
    return;
  }
  const std::string message =
      format("the controller refused %s (%s): host and firmware disagree about the protocol",
             message_type_name(static_cast<uint8_t>(type)), nak_reason_name(nak.reason));
  if (stream_.started()) {
    start_abort(ExitCode::kPortError, message, now);
  } else {
    finish(Ending{ExitCode::kPortError, message + ". Nothing was executed."});
  }
}

void StreamSession::on_nak_msg(const NakMsg& nak, TimePoint now) {
  if (!same_session(nak.session_id, now)) return;
  const auto reason = static_cast<uint8_t>(nak.reason);
  if (reason < stats_.naks.size()) ++stats_.naks[reason];
  quality(false);
  const SentFrame& frame = link_.frame(nak.rejected_seq);
  const bool corrupt = nak.reason == NakReason::kCorruptFrame;
  if (!corrupt) link_.note_refused(nak.rejected_seq);
  if (commands_.active()) {
    if (corrupt) {
      commands_.retransmit(now);  // idempotent; maybe it was the command that arrived broken
    } else if (commands_.take_refusal(nak)) {
      on_command_refused(nak, now);
      return;
    }
  }
  if (!stream_.started() || phase_ != Phase::kStreaming) return;
  if (stream_.on_nak(nak, frame, now)) return;
  if (!frame.valid || !frame.in_job) return;
  if (nak.reason == NakReason::kBadState) {
    enter_finishing(now);
    return;
  }
  start_abort(ExitCode::kPortError,
              format("the controller refused a %s frame (%s): host and firmware disagree about the "
                     "protocol",
                     message_type_name(static_cast<uint8_t>(frame.type)), nak_reason_name(nak.reason)),
              now);
}

}  // namespace autoseal::sender
