// The session as the coordinator of its parts (session.h): its lifecycle, timers, user requests,
// endings and progress reports. How it routes the controller's messages to the parts is in
// session_answers.cpp.
#include "autoseal/sender/session.h"

#include <algorithm>
#include <stdexcept>
#include <string>

#include "autoseal/sender/text_format.h"

namespace autoseal::sender {

namespace {

using std::chrono::milliseconds;
using Kind = HandshakeStep::Kind;

const Job& checked(const Job& job) {
  if (job.codes.size() > UINT32_MAX || job.first_index >= job.codes.size()) {
    throw std::invalid_argument("StreamSession: the job needs first_index < number of codes");
  }
  return job;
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
    : options_(options),
      observer_(observer),
      rtt_(options.timing.initial_rto, options.timing.min_rto, options.timing.max_rto),
      link_(writer, observer, stats_, options.first_seq),
      commands_(link_, rtt_, stats_),
      stream_(checked(job), options_, link_, rtt_, stats_, observer),
      handshake_(job, options_, phase_, link_, commands_, verdict_, observer) {
  rx_raw_.reserve(kMaxWireFrameSize * 2);
}

void StreamSession::on_bytes(std::span<const uint8_t> bytes, TimePoint now) {
  if (phase_ == Phase::kConnecting) handshake_.on_raw_bytes(bytes);
  for (const uint8_t byte : bytes) {
    ++stats_.rx_bytes;
    if (phase_ == Phase::kNotStarted || phase_ == Phase::kFinished) continue;
    receive_byte(byte, now);
  }
  pump(now);
}

// --- the job ----------------------------------------------------------------------------------

void StreamSession::follow(const HandshakeStep& step, TimePoint now) {
  if (step.kind == Kind::kStarted) {
    start_job_acked(step.next_index, step.credit, now);
    if (step.held) need_resume_ = true;
  } else if (step.kind == Kind::kEnded) {
    finish(step.ending);
  }
}

void StreamSession::start_job_acked(uint32_t next_index, uint32_t credit, TimePoint now) {
  verdict_.note_started();
  phase_ = Phase::kStreaming;
  stream_.start(next_index, credit, now);
  const uint32_t first = stream_.first_index();
  const uint32_t end = stream_.end_index();
  notice(Severity::kInfo, "start",
         format("job started: codes %u..%u (%u codes), controller queue %u, %u codes per frame",
                first, end - 1, end - first, hello() ? hello()->queue_capacity : 0u,
                stream_.frame_codes()));
}

void StreamSession::pump(TimePoint now) {
  if (phase_ == Phase::kStreaming) {
    if (!commands_.active()) {
      if (want_paused_ && !paused_confirmed_) {
        commands_.issue(PauseMsg{}, now, options_.timing.command_timeout);
      } else if (!want_paused_ && (paused_confirmed_ || need_resume_)) {
        commands_.issue(ResumeMsg{}, now, options_.timing.resume_timeout);
      }
    }
    stream_.send_frames(now);
    if (now >= heartbeat_deadline()) {
      link_.send(HeartbeatMsg{}, now);
      ++stats_.heartbeats;
    }
  }
  report_progress();
}

void StreamSession::enter_finishing(TimePoint now) {
  if (phase_ == Phase::kFinishing || phase_ == Phase::kFinished) return;
  phase_ = Phase::kFinishing;
  commands_.issue(GetStatusMsg{}, now, options_.timing.final_status_timeout);
}

void StreamSession::decide_finished_job(TimePoint /*now*/) {
  finish(verdict_.job_over(stream_.tally(), state_, last_status_));
}

// --- timers -----------------------------------------------------------------------------------

void StreamSession::begin(TimePoint now) {
  if (phase_ != Phase::kNotStarted) return;
  handshake_.begin(now);
  last_rx_ = now;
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
  follow(handshake_.service(now), now);
  if (phase_ == Phase::kFinished) return;
  if (commands_.service(now) == CommandChannel::Due::kGaveUp) on_command_timeout(now);
  if (phase_ == Phase::kFinished) return;
  if (phase_ == Phase::kStreaming && now - last_rx_ >= options_.timing.link_timeout) {
    start_abort(ExitCode::kLinkLost,
                format("link lost: no valid frame from the controller for %.1f s",
                       seconds_of(options_.timing.link_timeout)),
                now);
    return;
  }
  if (phase_ == Phase::kStreaming && now >= stream_.rto_deadline()) {
    quality(false);
    stream_.on_timeout(now);
  }
  pump(now);
}

void StreamSession::on_command_timeout(TimePoint now) {
  const char* name = message_type_name(static_cast<uint8_t>(commands_.type()));
  switch (phase_) {
    case Phase::kQuerying:
    case Phase::kClearing:
      follow(handshake_.on_gave_up(name), now);
      return;
    case Phase::kStarting:
    case Phase::kStreaming:
      start_abort(ExitCode::kLinkLost, format("link lost: %s was never answered", name), now);
      return;
    case Phase::kFinishing:
      decide_finished_job(now);
      return;
    case Phase::kAborting:
      finish(verdict_.abort_unconfirmed());
      return;
    default:
      return;
  }
}

TimePoint StreamSession::heartbeat_deadline() const {
  const TimePoint deadline = link_.last_tx() + options_.timing.heartbeat_interval;
  // Ask for credit early when the measured execution rate says a full frame's room is free.
  if (phase_ == Phase::kStreaming && state_ == ControllerState::kRunning && !want_paused_) {
    return std::min(deadline, stream_.credit_poll_due());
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
      t = handshake_.next_deadline();
      break;
    case Phase::kStreaming:
      t = std::min({last_rx_ + options_.timing.link_timeout, stream_.rto_deadline(), heartbeat_deadline()});
      break;
    default:
      break;
  }
  return std::min(t, commands_.next_deadline());
}

// --- user requests and endings ----------------------------------------------------------------

void StreamSession::request_pause(TimePoint now) {
  if (phase_ == Phase::kFinished || want_paused_) return;
  want_paused_ = true;
  notice(Severity::kInfo, "pause_requested", "pause requested");
  pump(now);
}

void StreamSession::request_resume(TimePoint now) {
  if (phase_ == Phase::kFinished) return;
  if (operator_hold_ && !want_paused_) {
    operator_hold_ = false;
    need_resume_ = true;  // lifts the board's feed hold from here
    notice(Severity::kInfo, "resume_requested", "resume requested (the board's feed hold)");
    pump(now);
    return;
  }
  if (!want_paused_) return;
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
    if (abort_requests_ > 1 && verdict_.abort_code() == ExitCode::kAborted) {
      finish(verdict_.interrupt_gave_up());
    }
    return;
  }
  start_abort(ExitCode::kAborted, "aborted by the user", now);
}

void StreamSession::on_port_failed(const std::string& reason, TimePoint /*now*/) {
  if (phase_ == Phase::kFinished) return;
  if (!handshake_.start_sent()) {
    finish(Ending{ExitCode::kPortError, "port error: " + reason});
    return;
  }
  finish(verdict_.port_failed(reason, stream_.tally(), phase_ == Phase::kAborting));
}

void StreamSession::start_abort(ExitCode code, const std::string& message, TimePoint now) {
  if (phase_ == Phase::kFinished || phase_ == Phase::kAborting) return;
  if (!handshake_.start_sent()) {
    finish(verdict_.stopped_before_job(code, message, state_));
    return;
  }
  phase_ = Phase::kAborting;
  verdict_.begin_abort(code, message);
  const Duration bound = code == ExitCode::kLinkLost
                             ? std::min<Duration>(options_.timing.abort_timeout, milliseconds(1000))
                             : options_.timing.abort_timeout;
  commands_.issue(AbortMsg{}, now, bound);
}

void StreamSession::controller_reset(uint32_t new_session, const std::string& how,
                                     std::optional<uint32_t> exact_done, TimePoint /*now*/) {
  reset_pending_ = false;
  JobTally tally = stream_.tally();
  const Ending ending = verdict_.controller_reset(tally, new_session, how, exact_done);
  stream_.adopt_done(tally.done_index);
  finish(ending);
}

void StreamSession::finish(const Ending& ending) {
  if (phase_ == Phase::kFinished) return;
  phase_ = Phase::kFinished;
  commands_.drop();
  verdict_.close(ending, stream_.tally());
  report_progress();
  observer_.on_finished(verdict_.outcome());
}

// --- reporting --------------------------------------------------------------------------------

Progress StreamSession::progress() const {
  Progress p;
  p.phase = phase_;
  p.first_index = stream_.first_index();
  p.end_index = stream_.end_index();
  p.done_index = stream_.done_index();
  p.acked_index = stream_.acked_index();
  p.sent_index = stream_.next_to_send();
  p.state = state_;
  p.hold_reason = hold_reason_;
  p.paused = want_paused_;
  p.link_quality = quality_;
  p.srtt = rtt_.srtt();
  p.codes_per_second = stream_.codes_per_second();
  return p;
}

void StreamSession::report_progress() {
  const uint32_t done = stream_.done_index();
  const uint32_t acked = stream_.acked_index();
  if (done == last_reported_done_ && acked == last_reported_acked_ &&
      state_ == last_reported_state_ && want_paused_ == last_reported_paused_) {
    return;
  }
  last_reported_done_ = done;
  last_reported_acked_ = acked;
  last_reported_state_ = state_;
  last_reported_paused_ = want_paused_;
  observer_.on_progress(progress());
}

void StreamSession::notice(Severity severity, const char* kind, const std::string& text) {
  observer_.on_notice(severity, kind, text);
}

void StreamSession::quality(bool good) { quality_ = 0.95 * quality_ + (good ? 0.05 : 0.0); }

}  // namespace autoseal::sender
