// The code stream: the job's codes on their way to the controller's queue. It sends CODES frames
// within the credit the controller grants (window_end) and at most max_frames_in_flight of them,
// keeps ONE record per CODES frame in flight (its seq and index range; the send time is the link's),
// advances on cumulative ACKs, goes back N (to the first unacknowledged index) on NAK(GAP),
// NAK(QUEUE_FULL), NAK(CORRUPT_FRAME), a partly queued frame and the adaptive retransmission
// timeout (RttEstimator), shrinks frames while many are lost and grows them back, sends a partial
// frame only when the queue runs low, measures the execution rate and says when to poll for credit.
// It is not the job's control: START, PAUSE, RESUME, ABORT, holds and the end are the session's.
#ifndef AUTOSEAL_SENDER_CODE_STREAM_H
#define AUTOSEAL_SENDER_CODE_STREAM_H

#include <cstdint>
#include <deque>

#include "autoseal/messages.h"
#include "autoseal/sender/link.h"
#include "autoseal/sender/rtt_estimator.h"
#include "autoseal/sender/session_types.h"
#include "autoseal/sender/verdict.h"

namespace autoseal::sender {

class CodeStream {
 public:
  // Frames never shrink below this many codes (or the most HELLO allows, if that is fewer).
  static constexpr uint32_t kSmallestFrame = 24;

  // `job.codes` must outlive the stream.
  CodeStream(const Job& job, const SessionOptions& options, Link& link, RttEstimator& rtt,
             SessionStats& stats, SessionObserver& observer);

  // Frame size and low water from the controller's HELLO (its frame limit and queue size).
  void fit_frames(const HelloMsg& hello);
  // START was acknowledged with this next index and credit: the job's frames may go.
  void start(uint32_t next_index, uint32_t credit, TimePoint now);

  // The controller's next_index (everything below it queued) and done_index (executed).
  void note_indices(uint32_t next_index, uint32_t done_index, TimePoint now);
  // An ACK of `frame` (a frame of the job): the new credit, and a rewind if the controller
  // queued only part of a current CODES frame.
  void on_ack(const AckMsg& ack, const SentFrame& frame, TimePoint now);
  // A NAK of `frame` during the job. Handles GAP, QUEUE_FULL and CORRUPT_FRAME (true); any other
  // reason is not the stream's (false).
  bool on_nak(const NakMsg& nak, const SentFrame& frame, TimePoint now);
  // The retransmission timer expired: back off and go back N.
  void on_timeout(TimePoint now);
  // Sends every CODES frame the credit, the in-flight limit and the frame-size rule allow.
  void send_frames(TimePoint now);
  // After a reset: the rebooted controller's report of how far the old session got.
  void adopt_done(uint32_t done_index) { done_ = done_index; }

  // When the oldest frame in flight times out; TimePoint::max() with nothing in flight.
  TimePoint rto_deadline() const;
  // While the job runs: when the measured execution rate says a full frame's room is free, no
  // earlier than one poll interval (or SRTT) after the last frame sent; max() when no poll helps.
  TimePoint credit_poll_due() const;

  bool started() const { return link_.epoch().in_job; }
  uint32_t first_index() const { return first_; }
  uint32_t end_index() const { return end_; }
  uint32_t next_to_send() const { return next_to_send_; }
  uint32_t acked_index() const { return acked_next_; }
  uint32_t done_index() const { return done_; }
  uint32_t window_end() const { return window_end_; }
  uint32_t frame_codes() const { return frame_codes_; }
  uint32_t generation() const { return link_.epoch().generation; }
  size_t frames_in_flight() const { return in_flight_.size(); }
  double codes_per_second() const { return rate_cps_; }
  JobTally tally() const { return JobTally{first_, end_, done_, acked_next_, started()}; }

 private:
  // One CODES frame on its way: sent, neither acknowledged nor replaced by a rewind.
  struct InFlight {
    uint8_t seq;
    uint32_t first_index;
    uint32_t end_index;
  };

  void take_credit(uint32_t next_index, uint32_t credit, TimePoint now);
  void rewind(const char* why);
  void record_frame_fate(bool delivered);
  bool send_frame(TimePoint now);
  const InFlight* in_flight(uint8_t seq) const;

  const Job job_;
  const SessionOptions& options_;
  Link& link_;
  RttEstimator& rtt_;
  SessionStats& stats_;
  SessionObserver& observer_;
  const uint32_t first_;
  const uint32_t end_;

  uint32_t frame_codes_ = 1;      // codes per CODES frame now
  uint32_t max_frame_codes_ = 1;  // the most HELLO and the queue allow
  double frame_loss_ = 0.0;       // recent share of CODES frames lost (EWMA)
  int frames_since_resize_ = 0;
  uint32_t low_water_ = 1;        // queue estimate below which a partial frame goes out
  uint32_t next_to_send_;
  uint32_t acked_next_;
  uint32_t done_;
  uint32_t high_sent_;            // one past the highest index ever sent
  uint32_t window_end_;           // codes below it fit in the controller's queue
  TimePoint window_time_{};       // when window_end_ was learnt
  std::deque<InFlight> in_flight_;
  bool rewind_pending_ = false;   // no answer yet to a frame of the current generation

  double rate_cps_ = 0.0;
  TimePoint rate_time_{};
  uint32_t rate_done_ = 0;
};

}  // namespace autoseal::sender

#endif  // AUTOSEAL_SENDER_CODE_STREAM_H
