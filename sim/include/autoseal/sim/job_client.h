// A minimal protocol client for tests and the benchmark (not the product's sender): connects,
// starts a job, streams its codes within the controller's credit, retransmits on timeout or NAK,
// sends heartbeats, and follows the controller to the end of the job. Transport-agnostic: bytes
// go out through a callback and come in through on_bytes(), so it runs against SimMachine in
// process or against sealsim over a real pty.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "autoseal/direction_code.h"
#include "autoseal/frame.h"
#include "autoseal/messages.h"

namespace autoseal::sim {

struct JobClientStats {
  uint32_t frames_sent = 0;
  uint32_t retransmits = 0;
  uint32_t naks = 0;
  uint32_t corrupt_replies = 0;
  uint32_t resets_seen = 0;  // HELLOs with a new session id during the job
};

class JobClient {
 public:
  using Writer = std::function<void(const uint8_t* data, size_t size)>;

  JobClient(Writer writer, std::vector<DirectionCode> codes);

  // Bytes from the controller.
  void on_bytes(const uint8_t* data, size_t size);
  // Drive the client; `now_ms` is the caller's clock (simulated or wall).
  void poll(uint64_t now_ms);

  bool done() const { return done_; }
  bool failed() const { return !error_.empty(); }
  const std::string& error() const { return error_; }
  const JobClientStats& stats() const { return stats_; }
  const std::optional<StatusMsg>& last_status() const { return last_status_; }
  uint32_t session_id() const { return session_id_; }

  // Options.
  uint32_t retransmit_ms = 150;
  uint32_t heartbeat_ms = 100;
  // After a controller reset mid-job: restart from the controller-reported done index (true)
  // or fail (false).
  bool resume_after_reset = true;

 private:
  enum class Phase { kConnecting, kStarting, kStreaming, kFinished };
  void handle_frame(const FrameDecoder& frame);
  void send_start();
  void send_codes();
  template <typename Message>
  void send(const Message& message, uint8_t seq);

  Writer writer_;
  std::vector<DirectionCode> codes_;
  FrameDecoder decoder_;
  Phase phase_ = Phase::kConnecting;
  uint32_t session_id_ = 0;
  uint8_t seq_ = 0;
  uint8_t start_seq_ = 0;
  uint32_t job_first_ = 0;
  uint32_t next_index_ = 0;    // first code not acknowledged
  uint32_t credit_ = 0;
  bool codes_outstanding_ = false;
  uint64_t now_ms_ = 0;
  uint64_t last_send_ms_ = 0;
  uint64_t last_heartbeat_ms_ = 0;
  bool have_sent_ = false;
  bool done_ = false;
  std::string error_;
  std::optional<StatusMsg> last_status_;
  JobClientStats stats_;
};

}  // namespace autoseal::sim
