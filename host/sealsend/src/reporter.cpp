#include "reporter.h"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdarg>
#include <string>

#include "autoseal/sender/text_format.h"

namespace autoseal::sealsend {

namespace {

using sender::Clock;

using sender::format;

double ms_of(sender::Duration d) { return static_cast<double>(d.count()) / 1000.0; }

std::string hex(std::span<const uint8_t> bytes) {
  std::string out;
  out.reserve(bytes.size() * 3);
  for (size_t i = 0; i < bytes.size(); ++i) {
    out += format(i == 0 ? "%02X" : " %02X", bytes[i]);
  }
  return out;
}

std::string clock_text(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0) return "--:--";
  const auto s = static_cast<long>(seconds + 0.5);
  if (s >= 3600) return format("%ld:%02ld:%02ld", s / 3600, (s / 60) % 60, s % 60);
  return format("%ld:%02ld", s / 60, s % 60);
}

const char* severity_name(sender::Severity s) {
  switch (s) {
    case sender::Severity::kDebug: return "debug";
    case sender::Severity::kInfo: return "info";
    case sender::Severity::kWarning: return "warning";
    case sender::Severity::kError: return "error";
  }
  return "info";
}

}  // namespace

std::string dropped_lines_text(uint64_t lines) {
  return format("%llu lines of output dropped: the terminal or pipe was not read",
                static_cast<unsigned long long>(lines));
}

Reporter::Reporter(const ReporterOptions& options, size_t output_queue_bytes)
    : options_(options),
      start_(Clock::now()),
      output_(output_queue_bytes,
              {STDOUT_FILENO, [this](uint64_t lines) {
                 if (options_.json) {
                   nlohmann::json j = {{"event", "output_dropped"},
                                       {"lines", lines},
                                       {"text", dropped_lines_text(lines)},
                                       {"t", std::round(elapsed_s() * 1000.0) / 1000.0}};
                   return j.dump() + "\n";
                 }
                 return options_.program + ": " + dropped_lines_text(lines) + "\n";
               }}) {}

double Reporter::elapsed_s() const {
  return std::chrono::duration<double>(Clock::now() - start_).count();
}

void Reporter::event(nlohmann::json j) {
  if (!options_.json) return;
  j["t"] = std::round(elapsed_s() * 1000.0) / 1000.0;
  output_.line(STDOUT_FILENO, j.dump() + "\n");
}

void Reporter::keep_event(nlohmann::json j) {
  if (!options_.json) return;
  j["t"] = std::round(elapsed_s() * 1000.0) / 1000.0;
  output_.keep(STDOUT_FILENO, j.dump() + "\n");
}

std::string Reporter::clear_bar() {
  if (!bar_visible_) return "";
  bar_visible_ = false;
  output_.transient(STDOUT_FILENO, "");  // an unwritten bar is not needed any more
  return "\r\033[K";
}

void Reporter::out_line(const std::string& text) { output_.line(STDOUT_FILENO, clear_bar() + text); }

void Reporter::info(const std::string& text) {
  if (options_.json) {
    event({{"event", "info"}, {"text", text}});
    return;
  }
  out_line(options_.program + ": " + text + "\n");
  draw_bar(true);
}

void Reporter::error(const std::string& text) {
  if (options_.json) keep_event({{"event", "error"}, {"text", text}});
  const std::string clear = clear_bar();
  if (!clear.empty()) output_.keep(STDOUT_FILENO, clear);
  output_.keep(STDERR_FILENO, options_.program + ": error: " + text + "\n");
}

void Reporter::warning(const char* kind, const std::string& text) {
  if (options_.json) keep_event({{"event", "notice"}, {"severity", "warning"}, {"kind", kind}, {"text", text}});
  const std::string clear = clear_bar();
  if (!clear.empty()) output_.keep(STDOUT_FILENO, clear);
  output_.keep(STDERR_FILENO, options_.program + ": warning: " + text + "\n");
}

void Reporter::text(const std::string& text) { output_.keep(STDOUT_FILENO, clear_bar() + text); }

void Reporter::live_line(const std::string& text) {
  if (!options_.tty || options_.json) return;
  output_.transient(STDOUT_FILENO, "\r\033[K" + text);
  bar_visible_ = true;
}

void Reporter::dump(const char* direction, const char* what, std::span<const uint8_t> wire) {
  if (!options_.verbose) return;
  const std::string clear = clear_bar();
  if (!clear.empty()) output_.line(STDOUT_FILENO, clear);
  output_.line(STDERR_FILENO, format("%9.3f %s %-28s %3zu B: %s\n", elapsed_s(), direction, what,
                                     wire.size(), hex(wire).c_str()));
}

void Reporter::on_frame_sent(uint8_t type, uint8_t seq, std::span<const uint8_t> wire) {
  dump("->", format("%s seq %u", message_type_name(type), seq).c_str(), wire);
}

void Reporter::on_frame_received(uint8_t type, uint8_t seq, std::span<const uint8_t> wire) {
  dump("<-", format("%s seq %u", message_type_name(type), seq).c_str(), wire);
}

void Reporter::on_invalid_frame(const char* problem, std::span<const uint8_t> wire) {
  dump("<-", format("invalid (%s)", problem).c_str(), wire);
  if (options_.json && options_.verbose) {
    event({{"event", "invalid_frame"}, {"problem", problem}, {"bytes", wire.size()}});
  }
}

void Reporter::on_hello(const HelloMsg& h) {
  // One run talks to one controller through several sessions (the machine's, the job's): its
  // HELLO is reported once per controller session.
  if (h.session_id == last_hello_session_) return;
  last_hello_session_ = h.session_id;
  const std::string text = format(
      "controller: protocol %u, firmware %u.%u.%u, session 0x%08X, queue %u codes, step %.4g mm "
      "(%u counts), %u codes per frame, reset cause %s",
      h.protocol_version, h.firmware_major, h.firmware_minor, h.firmware_patch, h.session_id,
      h.queue_capacity, h.step_um / 1000.0, h.counts_per_step, h.max_codes_per_frame,
      reset_cause_name(h.reset_cause));
  if (options_.json) {
    event({{"event", "hello"},
           {"protocol_version", h.protocol_version},
           {"firmware", format("%u.%u.%u", h.firmware_major, h.firmware_minor, h.firmware_patch)},
           {"session_id", h.session_id},
           {"queue_capacity", h.queue_capacity},
           {"counts_per_step", h.counts_per_step},
           {"step_um", h.step_um},
           {"max_codes_per_frame", h.max_codes_per_frame},
           {"reset_cause", reset_cause_name(h.reset_cause)}});
  } else if (!options_.quiet_hello || options_.verbose) {
    info(text);
  }
}

void Reporter::on_status(const StatusMsg& s) {
  if (!options_.json) return;
  event({{"event", "status"},
         {"state", controller_state_name(s.state)},
         {"fault", fault_code_name(s.fault)},
         {"fault_text", fault_description(s.fault, s.internal_fault, s.fault_detail)},
         {"homed", (s.flags & kFlagHomed) != 0},
         {"machine_counts", {s.machine_x_counts, s.machine_y_counts}},
         {"inputs", s.inputs},
         {"job_end", job_end_name(s.job_end)},
         {"internal_fault", internal_fault_name(s.internal_fault)},
         {"hold_reason", hold_reason_name(s.hold_reason)},
         {"done_index", s.done_index},
         {"next_index", s.next_index},
         {"end_index", s.end_index},
         {"position_steps", {s.position_x_steps, s.position_y_steps}},
         {"queue_used", s.queue_used},
         {"underruns", s.underruns},
         {"crc_errors", s.link.crc_errors},
         {"framing_errors", s.link.framing_errors},
         {"duplicates", s.link.duplicates},
         {"naks_sent", s.link.naks_sent},
         {"uart_overruns", s.link.uart_overruns},
         {"uart_frame_errors", s.link.uart_frame_errors}});
}

void Reporter::on_progress(const sender::Progress& p) {
  const bool first = !have_progress_ || progress_.phase != sender::Phase::kStreaming;
  if (p.phase == sender::Phase::kStreaming && first) {
    job_start_ = Clock::now();
    job_start_done_ = p.done_index;
    last_plain_ = job_start_;
  }
  progress_ = p;
  have_progress_ = true;
  const bool state_changed = p.state != last_state_;
  last_state_ = p.state;
  if (options_.json) {
    const auto now = Clock::now();
    if (state_changed || now - last_plain_ >= std::chrono::milliseconds(250) ||
        p.done_index == p.end_index) {
      last_plain_ = now;
      event({{"event", "progress"},
             {"done_index", p.done_index},
             {"acked_index", p.acked_index},
             {"first_index", p.first_index},
             {"end_index", p.end_index},
             {"state", p.state ? controller_state_name(*p.state) : "unknown"},
             {"paused", p.paused},
             {"link_quality", std::round(p.link_quality * 1000.0) / 1000.0},
             {"srtt_ms", ms_of(p.srtt)}});
    }
    return;
  }
  if (options_.tty) {
    draw_bar(state_changed);
    return;
  }
  if (p.phase != sender::Phase::kStreaming) return;
  // Plain log: a line every tenth of the job or every 10 s, and at state changes.
  const auto now = Clock::now();
  const uint32_t total = p.end_index - p.first_index;
  const uint32_t step = std::max<uint32_t>(1, total / 10);
  if (state_changed || p.done_index >= last_plain_done_ + step ||
      now - last_plain_ >= std::chrono::seconds(10)) {
    last_plain_ = now;
    last_plain_done_ = p.done_index;
    out_line(format("sealsend: %u/%u codes executed (%.1f%%), %u acknowledged, %s, link %.0f%%\n",
                    p.done_index - p.first_index, total,
                    total ? 100.0 * (p.done_index - p.first_index) / total : 100.0,
                    p.acked_index - p.first_index,
                    p.state ? controller_state_name(*p.state) : "unknown", p.link_quality * 100.0));
  }
}

void Reporter::draw_bar(bool force) {
  if (!options_.tty || options_.json || !have_progress_) return;
  if (progress_.phase != sender::Phase::kStreaming && progress_.phase != sender::Phase::kAborting &&
      progress_.phase != sender::Phase::kFinishing) {
    return;
  }
  const auto now = Clock::now();
  if (!force && now - last_draw_ < std::chrono::milliseconds(100)) return;
  last_draw_ = now;
  const sender::Progress& p = progress_;
  const uint32_t total = p.end_index - p.first_index;
  const uint32_t done = p.done_index - p.first_index;
  const uint32_t acked = p.acked_index - p.first_index;
  const double fraction = total ? static_cast<double>(done) / total : 1.0;
  const double acked_fraction = total ? static_cast<double>(acked) / total : 1.0;
  constexpr int kWidth = 30;
  std::string bar(kWidth, ' ');
  const int done_cells = static_cast<int>(fraction * kWidth);
  const int acked_cells = static_cast<int>(acked_fraction * kWidth);
  for (int i = 0; i < kWidth; ++i) {
    bar[static_cast<size_t>(i)] = i < done_cells ? '#' : (i < acked_cells ? '-' : ' ');
  }
  const double run_s = std::chrono::duration<double>(now - job_start_).count();
  const double rate = run_s > 0.5 ? (p.done_index - job_start_done_) / run_s : 0.0;
  const double eta = rate > 0 ? (p.end_index - p.done_index) / rate : -1.0;
  std::string state = p.state ? controller_state_name(*p.state) : "?";
  if (p.paused) state += " (paused: p to resume)";
  // Transient: a reader who stalls gets the newest bar when he reads again, not every one since.
  output_.transient(
      STDOUT_FILENO,
      format("\r\033[K[%s] %5.1f%%  done %u  acked %u / %u  ETA %s  link %3.0f%%  rtt %.0f ms  %s",
             bar.c_str(), fraction * 100.0, done, acked, total, clock_text(eta).c_str(),
             p.link_quality * 100.0, ms_of(p.srtt), state.c_str()));
  bar_visible_ = true;
}

void Reporter::on_notice(sender::Severity severity, const char* kind, const std::string& text) {
  if (options_.json) {
    if (severity != sender::Severity::kDebug || options_.verbose) {
      event({{"event", "notice"}, {"severity", severity_name(severity)}, {"kind", kind}, {"text", text}});
    }
    return;
  }
  if (severity == sender::Severity::kDebug && !options_.verbose) return;
  info(severity == sender::Severity::kWarning ? "warning: " + text : text);
}

void Reporter::on_finished(const sender::Outcome& outcome) {
  if (options_.tty && !options_.json) draw_bar(true);
  const std::string clear = clear_bar();
  if (!clear.empty()) output_.keep(STDOUT_FILENO, clear);
  (void)outcome;
}

void Reporter::summary(const sender::StreamSession& session, const std::string& resume_command) {
  const sender::Outcome& o = session.outcome();
  const sender::SessionStats& s = session.stats();
  const sender::Progress p = session.progress();
  const double seconds = elapsed_s();
  const uint32_t total = p.end_index - p.first_index;
  const uint32_t executed = o.done_index - p.first_index;
  const double per_code =
      executed ? static_cast<double>(s.tx_bytes + s.rx_bytes) / executed : 0.0;
  const auto& rtt = session.rtt();
  const std::optional<StatusMsg>& status = session.last_status();
  uint64_t nak_total = 0;
  for (uint64_t n : s.naks) nak_total += n;

  // Counted before the summary is queued; the summary itself is never dropped.
  const uint64_t dropped = output_.dropped_lines();

  if (options_.json) {
    nlohmann::json j = {
        {"event", "summary"},
        {"exit_code", sender::to_int(o.code)},
        {"result", sender::exit_code_name(o.code)},
        {"message", o.message},
        {"first_index", p.first_index},
        {"end_index", p.end_index},
        {"done_index", o.done_index},
        {"acked_index", o.acked_index},
        {"motors_off_confirmed", o.motors_off_confirmed},
        {"seconds", seconds},
        {"tx_bytes", s.tx_bytes},
        {"rx_bytes", s.rx_bytes},
        {"bytes_per_code", per_code},
        {"tx_frames", s.tx_frames},
        {"rx_frames", s.rx_frames},
        {"invalid_frames", s.invalid_frames},
        {"codes_sent", s.codes_sent},
        {"codes_retransmitted", s.codes_retransmitted},
        {"code_frames_retransmitted", s.code_frames_retransmitted},
        {"command_retransmits", s.command_retransmits},
        {"rewinds", s.rewinds},
        {"timeouts", s.timeouts},
        {"naks", nak_total},
        {"heartbeats", s.heartbeats},
        {"output_lines_dropped", dropped},
        {"rtt_ms", {{"min", ms_of(rtt.min_sample())}, {"mean", ms_of(rtt.mean_sample())},
                    {"max", ms_of(rtt.max_sample())}, {"srtt", ms_of(rtt.srtt())},
                    {"rto", ms_of(rtt.rto())}, {"samples", rtt.samples()}}},
    };
    if (o.fault) {
      j["fault"] = fault_code_name(*o.fault);
      j["fault_text"] = fault_description(*o.fault, o.internal_fault, o.fault_detail);
    }
    if (o.refusal) j["refusal"] = nak_reason_name(*o.refusal);
    if (o.operator_abort) j["operator_abort"] = true;
    if (!resume_command.empty()) j["resume_command"] = resume_command;
    if (status) {
      j["controller"] = {{"underruns", status->underruns},
                         {"crc_errors", status->link.crc_errors},
                         {"framing_errors", status->link.framing_errors},
                         {"duplicates", status->link.duplicates},
                         {"naks_sent", status->link.naks_sent},
                         {"uart_overruns", status->link.uart_overruns},
                         {"uart_frame_errors", status->link.uart_frame_errors}};
    }
    keep_event(j);
    if (o.code != sender::ExitCode::kDone) {
      // Scripts read the JSON; a person watching still gets the reason on stderr.
      std::string text = "sealsend: error: " + o.message + "\n";
      if (!resume_command.empty()) text += "sealsend: to continue: " + resume_command + "\n";
      output_.keep(STDERR_FILENO, text);
    }
    return;
  }
  std::string out = clear_bar();
  out += "sealsend summary\n";
  out += format("  result:       %s (exit %d)\n", sender::exit_code_name(o.code),
                sender::to_int(o.code));
  if (o.job_started) {
    out += format("  codes:        %u of %u executed (indices %u..%u), %u acknowledged\n",
                  executed, total, p.first_index, p.end_index - 1, o.acked_index - p.first_index);
  }
  out += format("  time:         %.1f s\n", seconds);
  out += format("  wire:         %llu B sent, %llu B received%s\n",
                static_cast<unsigned long long>(s.tx_bytes),
                static_cast<unsigned long long>(s.rx_bytes),
                executed ? format(", %.3f B per executed code", per_code).c_str() : "");
  out += format("  retransmits:  %llu codes in %llu frames, %llu go-back-N, %llu timeouts, %llu command resends, %llu NAKs\n",
                static_cast<unsigned long long>(s.codes_retransmitted),
                static_cast<unsigned long long>(s.code_frames_retransmitted),
                static_cast<unsigned long long>(s.rewinds), static_cast<unsigned long long>(s.timeouts),
                static_cast<unsigned long long>(s.command_retransmits),
                static_cast<unsigned long long>(nak_total));
  out += format("  invalid:      %llu frames received broken\n",
                static_cast<unsigned long long>(s.invalid_frames));
  if (rtt.has_samples()) {
    out += format("  rtt:          min %.1f / mean %.1f / max %.1f ms, smoothed %.1f ms, timeout %.0f ms\n",
                  ms_of(rtt.min_sample()), ms_of(rtt.mean_sample()), ms_of(rtt.max_sample()),
                  ms_of(rtt.srtt()), ms_of(rtt.rto()));
  }
  if (status) {
    out += format("  controller:   underruns %u, crc errors %u, framing errors %u, duplicates %u, "
                  "NAKs sent %u, UART overruns %u, UART frame errors %u\n",
                  status->underruns, status->link.crc_errors, status->link.framing_errors,
                  status->link.duplicates, status->link.naks_sent, status->link.uart_overruns,
                  status->link.uart_frame_errors);
  }
  if (dropped != 0) out += "  output:       " + dropped_lines_text(dropped) + "\n";
  if (o.code == sender::ExitCode::kDone) out += "sealsend: " + o.message + "\n";
  output_.keep(STDOUT_FILENO, out);
  if (o.code != sender::ExitCode::kDone) {
    error(o.message);
    if (!resume_command.empty()) {
      output_.keep(STDERR_FILENO, "sealsend: to continue: " + resume_command + "\n");
    }
  }
}

}  // namespace autoseal::sealsend
