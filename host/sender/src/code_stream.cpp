// The code stream: credit, go-back-N, adaptive timeout and frame sizing (code_stream.h).
#include "autoseal/sender/code_stream.h"

#include <algorithm>
#include <chrono>

#include "autoseal/sender/text_format.h"

namespace autoseal::sender {

using std::chrono::duration_cast;

CodeStream::CodeStream(const Job& job, const SessionOptions& options, Link& link, RttEstimator& rtt,
                       SessionStats& stats, SessionObserver& observer)
    : job_(job),
      options_(options),
      link_(link),
      rtt_(rtt),
      stats_(stats),
      observer_(observer),
      first_(job.first_index),
      end_(static_cast<uint32_t>(job.codes.size())),
      next_to_send_(job.first_index),
      acked_next_(job.first_index),
      done_(job.first_index),
      high_sent_(job.first_index),
      window_end_(job.first_index) {}

void CodeStream::fit_frames(const HelloMsg& hello) {
  frame_codes_ = std::min<uint32_t>(hello.max_codes_per_frame, kMaxCodesPerFrame);
  if (hello.queue_capacity < 2 * frame_codes_) {
    frame_codes_ = std::max<uint32_t>(1, hello.queue_capacity / 2u);
  }
  max_frame_codes_ = frame_codes_;
  stats_.min_frame_codes = frame_codes_;
  low_water_ = std::max<uint32_t>(1, std::min<uint32_t>(frame_codes_, hello.queue_capacity / 4u));
}

void CodeStream::start(uint32_t next_index, uint32_t credit, TimePoint now) {
  link_.epoch().in_job = true;
  acked_next_ = done_ = next_to_send_ = high_sent_ = first_;
  take_credit(next_index, credit, now);
  rate_time_ = now;
  rate_done_ = done_;
}

void CodeStream::take_credit(uint32_t next_index, uint32_t credit, TimePoint now) {
  const uint64_t window = static_cast<uint64_t>(next_index) + credit;
  window_end_ = static_cast<uint32_t>(std::min<uint64_t>(window, end_));
  window_time_ = now;
}

void CodeStream::note_indices(uint32_t next_index, uint32_t done_index, TimePoint now) {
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
    if (dt >= std::chrono::milliseconds(50)) {
      const double instant = (done_index - rate_done_) / seconds_of(dt);
      rate_cps_ = rate_cps_ > 0 ? 0.7 * rate_cps_ + 0.3 * instant : instant;
      rate_time_ = now;
      rate_done_ = done_index;
    }
    done_ = done_index;
  }
}

const CodeStream::InFlight* CodeStream::in_flight(uint8_t seq) const {
  for (const InFlight& f : in_flight_) {
    if (f.seq == seq) return &f;
  }
  return nullptr;
}

void CodeStream::on_ack(const AckMsg& ack, const SentFrame& frame, TimePoint now) {
  take_credit(ack.next_index, ack.credit, now);
  if (frame.generation != generation()) return;  // an answer to a frame a rewind replaced
  rewind_pending_ = false;
  if (frame.type != MessageType::kCodes) return;
  // Still in flight after note_indices(): the ACK's next_index lies inside the frame.
  const InFlight* codes = in_flight(ack.acked_seq);
  if (codes != nullptr && ack.next_index >= codes->first_index && ack.next_index < codes->end_index) {
    rewind("the controller queued only part of a CODES frame");
  }
}

bool CodeStream::on_nak(const NakMsg& nak, const SentFrame& frame, TimePoint now) {
  note_indices(nak.next_index, done_, now);
  const bool current = frame.valid && frame.generation == generation();
  switch (nak.reason) {
    case NakReason::kGap:
    case NakReason::kQueueFull:
      if (current && frame.type == MessageType::kCodes) {
        if (nak.reason == NakReason::kQueueFull) {
          window_end_ = acked_next_;
          window_time_ = now;
        }
        rewind(nak.reason == NakReason::kGap ? "NAK(GAP)" : "NAK(QUEUE_FULL)");
      } else {
        ++stats_.stale_answers;
      }
      return true;
    case NakReason::kCorruptFrame:
      if (next_to_send_ > acked_next_ && !rewind_pending_) {
        rewind("NAK(CORRUPT_FRAME)");
      } else {
        ++stats_.stale_answers;
      }
      return true;
    default:
      return false;
  }
}

void CodeStream::on_timeout(TimePoint /*now*/) {
  ++stats_.timeouts;
  rtt_.back_off();
  rewind("retransmission timeout");
}

void CodeStream::rewind(const char* why) {
  if (next_to_send_ == acked_next_ && in_flight_.empty()) return;
  ++stats_.rewinds;
  ++link_.epoch().generation;
  rewind_pending_ = true;
  const uint32_t from = next_to_send_;
  next_to_send_ = acked_next_;
  if (!in_flight_.empty()) record_frame_fate(false);  // the first one was lost; the rest follow it
  in_flight_.clear();
  observer_.on_notice(Severity::kDebug, "retransmit",
                      format("%s: sending again from code %u (had sent up to %u)", why, acked_next_, from));
}

// Shrinks CODES frames while many are lost (a noisy line loses long frames far more often) and
// grows them back when the line is clean, where long frames cost the fewest bytes per code.
void CodeStream::record_frame_fate(bool delivered) {
  frame_loss_ = 0.8 * frame_loss_ + (delivered ? 0.0 : 0.2);
  if (++frames_since_resize_ < 6) return;
  if (frame_loss_ > 0.3 && frame_codes_ > kSmallestFrame) {
    frame_codes_ = std::max(kSmallestFrame, frame_codes_ / 2);
  } else if (frame_loss_ < 0.08 && frame_codes_ < max_frame_codes_) {
    frame_codes_ = std::min(max_frame_codes_, frame_codes_ * 2);
  } else {
    return;
  }
  frames_since_resize_ = 0;
  stats_.min_frame_codes = std::min(stats_.min_frame_codes, frame_codes_);
  observer_.on_notice(Severity::kDebug, "frame_size",
                      format("%.0f%% of recent CODES frames lost: now %u codes per frame",
                             frame_loss_ * 100.0, frame_codes_));
}

void CodeStream::send_frames(TimePoint now) {
  while (send_frame(now)) {
  }
}

bool CodeStream::send_frame(TimePoint now) {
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
  const uint8_t seq = link_.send(message, now);
  in_flight_.push_back(InFlight{seq, next_to_send_, next_to_send_ + count});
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

TimePoint CodeStream::rto_deadline() const {
  if (in_flight_.empty()) return TimePoint::max();
  return link_.frame(in_flight_.front().seq).sent + rtt_.rto();
}

TimePoint CodeStream::credit_poll_due() const {
  if (next_to_send_ >= end_ || rate_cps_ <= 0.0) return TimePoint::max();
  const uint32_t available = window_end_ > next_to_send_ ? window_end_ - next_to_send_ : 0;
  const uint32_t wanted = std::min(frame_codes_, end_ - next_to_send_);
  if (available >= wanted) return TimePoint::max();
  const auto wait = Duration(static_cast<int64_t>((wanted - available) / rate_cps_ * 1e6));
  const TimePoint predicted = window_time_ + wait;
  const TimePoint earliest = link_.last_tx() + std::max(options_.timing.min_poll_interval, rtt_.srtt());
  return std::max(predicted, earliest);
}

}  // namespace autoseal::sender
