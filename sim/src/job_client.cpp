#include "autoseal/sim/job_client.h"

#include <algorithm>

namespace autoseal::sim {

JobClient::JobClient(Writer writer, std::vector<DirectionCode> codes)
    : writer_(std::move(writer)), codes_(std::move(codes)) {}

template <typename Message>
void JobClient::send(const Message& message, uint8_t seq) {
  // A leading delimiter ends whatever line noise came before, so noise costs at most one frame.
  uint8_t wire[kMaxWireFrameSize + 1];
  wire[0] = kFrameDelimiter;
  const size_t n = encode_message(message, seq, wire + 1, sizeof wire - 1);
  if (n == 0) {
    error_ = "cannot encode a request";
    return;
  }
  writer_(wire, n + 1);
  ++stats_.frames_sent;
  last_send_ms_ = now_ms_;
  have_sent_ = true;
}

void JobClient::send_start() {
  StartMsg start{job_first_, static_cast<uint32_t>(codes_.size())};
  send(start, start_seq_);
}

void JobClient::send_codes() {
  CodesMsg m{};
  m.first_index = next_index_;
  const uint32_t end = static_cast<uint32_t>(codes_.size());
  const uint32_t n = std::min({credit_, end - next_index_, uint32_t{kMaxCodesPerFrame}});
  for (uint32_t i = 0; i < n; ++i) m.push(codes_[next_index_ + i]);
  codes_outstanding_ = true;
  send(m, ++seq_);
}

void JobClient::on_bytes(const uint8_t* data, size_t size) {
  for (size_t i = 0; i < size; ++i) {
    const FrameStatus status = decoder_.push(data[i]);
    if (status == FrameStatus::kFrame) {
      handle_frame(decoder_);
    } else if (status != FrameStatus::kPending) {
      ++stats_.corrupt_replies;
    }
  }
}

void JobClient::handle_frame(const FrameDecoder& frame) {
  HelloMsg hello;
  AckMsg ack;
  NakMsg nak;
  StatusMsg status;
  if (decode_message(frame, &hello) == DecodeResult::kOk) {
    if (phase_ == Phase::kConnecting) {
      session_id_ = hello.session_id;
      phase_ = Phase::kStarting;
      start_seq_ = ++seq_;
      send_start();
    } else if (hello.session_id != session_id_ && phase_ != Phase::kFinished) {
      // The controller reset: its queue and position reference are gone.
      ++stats_.resets_seen;
      if (!resume_after_reset) {
        error_ = "controller reset during the job";
        return;
      }
      session_id_ = hello.session_id;
      job_first_ = last_status_ ? last_status_->done_index : job_first_;
      phase_ = Phase::kStarting;
      codes_outstanding_ = false;
      start_seq_ = ++seq_;
      send_start();
    }
    return;
  }
  if (decode_message(frame, &status) == DecodeResult::kOk) {
    if (status.session_id != session_id_) return;
    last_status_ = status;
    if (status.state == ControllerState::kFault) {
      error_ = std::string("controller fault: ") + fault_code_name(status.fault);
    } else if (status.state == ControllerState::kHold && phase_ == Phase::kStreaming) {
      send(ResumeMsg{}, ++seq_);
    } else if (status.state == ControllerState::kIdle && phase_ == Phase::kStreaming &&
               status.done_index == codes_.size()) {
      phase_ = Phase::kFinished;
      done_ = true;
    }
    return;
  }
  if (decode_message(frame, &ack) == DecodeResult::kOk) {
    if (ack.session_id != session_id_) return;
    if (last_status_) {
      last_status_->done_index = ack.done_index;
    } else {
      StatusMsg s{};
      s.done_index = ack.done_index;
      last_status_ = s;
    }
    if (phase_ == Phase::kStarting && ack.acked_seq == start_seq_) {
      phase_ = Phase::kStreaming;
      next_index_ = ack.next_index;
    }
    if (phase_ == Phase::kStreaming) {
      next_index_ = std::max(next_index_, ack.next_index);
      credit_ = ack.credit;
      if (ack.acked_seq == seq_) codes_outstanding_ = false;
      if (ack.state == ControllerState::kIdle && ack.done_index == codes_.size()) {
        phase_ = Phase::kFinished;
        done_ = true;
      }
    }
    return;
  }
  if (decode_message(frame, &nak) == DecodeResult::kOk) {
    ++stats_.naks;
    if (nak.session_id != session_id_ && phase_ != Phase::kConnecting) return;
    switch (nak.reason) {
      case NakReason::kGap:
        next_index_ = nak.next_index;
        codes_outstanding_ = false;
        break;
      case NakReason::kQueueFull:
        credit_ = 0;
        codes_outstanding_ = false;
        break;
      case NakReason::kCorruptFrame:
        last_send_ms_ = 0;  // resend what is outstanding at the next poll
        break;
      case NakReason::kBadState:
        if (phase_ == Phase::kStarting) {
          send(AbortMsg{}, ++seq_);  // left over from an earlier job: end it, then start again
          start_seq_ = ++seq_;
        } else {
          codes_outstanding_ = false;
        }
        break;
      default:
        error_ = std::string("controller refused a request: ") + nak_reason_name(nak.reason);
        break;
    }
  }
}

void JobClient::poll(uint64_t now_ms) {
  now_ms_ = now_ms;
  if (done_ || failed()) return;
  const bool timed_out = !have_sent_ || now_ms - last_send_ms_ >= retransmit_ms;
  switch (phase_) {
    case Phase::kConnecting:
      if (timed_out) send(ConnectMsg{}, ++seq_);
      return;
    case Phase::kStarting:
      if (timed_out) {
        if (have_sent_) ++stats_.retransmits;
        send_start();
      }
      return;
    case Phase::kStreaming:
      break;
    case Phase::kFinished:
      return;
  }
  if (codes_outstanding_ && timed_out) {
    ++stats_.retransmits;
    codes_outstanding_ = false;
  }
  if (!codes_outstanding_ && next_index_ < codes_.size() && credit_ > 0) {
    send_codes();
  }
  if (now_ms - last_heartbeat_ms_ >= heartbeat_ms) {
    last_heartbeat_ms_ = now_ms;
    send(HeartbeatMsg{}, ++seq_);  // keeps the link alive; its ACK brings credit and done_index
  }
}

}  // namespace autoseal::sim
