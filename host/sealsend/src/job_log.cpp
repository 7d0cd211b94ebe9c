// The job log (job_log.h).
#include "job_log.h"

#include <fcntl.h>
#include <openssl/evp.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <stdexcept>

#include "autoseal/messages.h"
#include "autoseal/sender/exit_code.h"

namespace autoseal::sealsend {

namespace {

// Letters, digits, '.', '_' and '-' kept, everything else '_'; never "", "." or "..".
std::string file_name_safe(std::string_view text) {
  std::string out;
  for (const char c : text) {
    const bool keep = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                      c == '.' || c == '_' || c == '-';
    out += keep ? c : '_';
  }
  if (out.empty()) return "unknown";
  if (out[0] == '.') out[0] = '_';
  return out;
}

double seconds_between(sender::TimePoint from, sender::TimePoint to) {
  return std::chrono::duration<double>(to - from).count();
}

std::string host_name() {
  char name[256] = {};
  if (::gethostname(name, sizeof name - 1) != 0) return "";
  return name;
}

}  // namespace

MachineIdentity machine_identity(const std::string& usb_serial, const std::string& port_path) {
  if (!usb_serial.empty()) return {file_name_safe(usb_serial), "usb_serial"};
  std::string_view port = port_path;
  if (port.starts_with("/dev/")) port.remove_prefix(5);
  while (port.starts_with("/")) port.remove_prefix(1);
  return {file_name_safe(port), "port"};
}

std::string default_job_log_path(const std::string& machine, std::string* problem) {
  namespace fs = std::filesystem;
  fs::path base;
  const char* state = std::getenv("XDG_STATE_HOME");
  const char* home = std::getenv("HOME");
  if (state != nullptr && state[0] == '/') {
    base = state;
  } else if (home != nullptr && home[0] == '/') {
    base = fs::path(home) / ".local" / "state";
  } else {
    *problem = "neither $XDG_STATE_HOME nor $HOME is an absolute path, so the machine's job log has "
               "no place (give --job-log FILE, or --no-job-log)";
    return "";
  }
  return (base / "autoseal" / "jobs" / (machine + ".jsonl")).string();
}

std::string sha256_hex(std::string_view bytes) {
  unsigned char digest[EVP_MAX_MD_SIZE];
  unsigned int size = 0;
  if (EVP_Digest(bytes.data(), bytes.size(), digest, &size, EVP_sha256(), nullptr) != 1) {
    throw std::runtime_error("the SHA-256 of the codes file failed (OpenSSL's EVP_Digest)");
  }
  std::string hex;
  char byte[3];
  for (unsigned int i = 0; i < size; ++i) {
    std::snprintf(byte, sizeof byte, "%02x", digest[i]);
    hex += byte;
  }
  return hex;
}

std::string iso8601_utc_ms(WallClock::time_point t) {
  const auto ms = std::chrono::floor<std::chrono::milliseconds>(t.time_since_epoch()).count();
  const std::time_t seconds = static_cast<std::time_t>(ms / 1000);
  std::tm utc{};
  ::gmtime_r(&seconds, &utc);
  char text[40];
  const size_t n = std::strftime(text, sizeof text, "%Y-%m-%dT%H:%M:%S", &utc);
  std::snprintf(text + n, sizeof text - n, ".%03dZ", static_cast<int>(ms % 1000));
  return text;
}

void JobTrace::on_progress(const sender::Progress& p) {
  const sender::TimePoint now = sender::Clock::now();
  if (!streaming_since_ && p.phase == sender::Phase::kStreaming) {
    streaming_since_ = now;
    done_index_ = p.done_index;
  }
  if (streaming_since_ && p.done_index > done_index_) last_code_at_ = now;
  done_index_ = std::max(done_index_, p.done_index);
  // While the carriage brakes codes still complete: the pause is at the index it held at.
  if (holding_) pauses_.back().index = done_index_;
}

void JobTrace::on_notice(sender::Severity, const char* kind, const std::string&) {
  const std::string_view k = kind;
  std::optional<HoldReason> reason;
  if (k == "pause") reason = HoldReason::kHostPause;
  if (k == "operator_hold") reason = HoldReason::kOperator;
  if (k == "hold") reason = HoldReason::kLinkLost;
  if (reason && !holding_) {
    holding_ = true;
    hold_began_ = sender::Clock::now();
    pauses_.push_back({done_index_, hold_reason_name(*reason), WallClock::now(), std::nullopt});
  } else if (k == "resume" && holding_) {
    holding_ = false;
    pauses_.back().held_s = seconds_between(hold_began_, sender::Clock::now());
  }
}

std::optional<double> JobTrace::run_s() const {
  if (!streaming_since_ || !last_code_at_) return std::nullopt;
  return seconds_between(*streaming_since_, *last_code_at_);
}

nlohmann::json job_record(const JobFacts& facts, const sender::StreamSession& session,
                          const JobTrace& trace) {
  using nlohmann::json;
  const sender::Outcome& o = session.outcome();
  const sender::Progress p = session.progress();
  json codes = {{"path", facts.codes_path},
                {"sha256", sha256_hex(facts.codes_bytes)},
                {"bytes", facts.codes_bytes.size()},
                {"codes", facts.file->codes.size()}};
  if (facts.file->source) codes["source"] = *facts.file->source;
  if (facts.file->step_mm) codes["step_mm"] = *facts.file->step_mm;

  json controller = json::object();
  if (const auto& hello = session.hello()) {
    char firmware[32];
    std::snprintf(firmware, sizeof firmware, "%u.%u.%u", hello->firmware_major, hello->firmware_minor,
                  hello->firmware_patch);
    controller = {{"firmware", firmware},
                  {"protocol_version", hello->protocol_version},
                  {"session_id", hello->session_id}};
  }
  if (o.new_session_id) controller["session_id_after_reset"] = *o.new_session_id;

  json outcome = {{"exit_code", sender::to_int(o.code)},
                  {"result", sender::exit_code_name(o.code)},
                  {"message", o.message},
                  {"motors_off_confirmed", o.motors_off_confirmed}};
  if (o.refusal) outcome["refusal"] = nak_reason_name(*o.refusal);
  if (o.operator_abort) outcome["operator_abort"] = true;

  json pauses = json::array();
  for (const JobTrace::Pause& pause : trace.pauses()) {
    json j = {{"index", pause.index}, {"reason", pause.reason}, {"at", iso8601_utc_ms(pause.at)}};
    j["held_s"] = pause.held_s ? json(*pause.held_s) : json();
    pauses.push_back(j);
  }
  json faults = json::array();
  if (o.fault) {
    faults.push_back({{"fault", fault_code_name(*o.fault)},
                      {"text", fault_description(*o.fault, o.internal_fault, o.fault_detail)},
                      {"index", o.done_index}});
  }
  const std::optional<double> run_s = trace.run_s();

  json record = {{"schema", kJobLogSchema},
                 {"start_time", iso8601_utc_ms(facts.start)},
                 {"end_time", iso8601_utc_ms(facts.end)},
                 {"machine", facts.machine.name},
                 {"machine_from", facts.machine.from},
                 {"port", facts.port},
                 {"host", host_name()},
                 {"codes_file", codes},
                 {"controller", controller},
                 {"first_index", p.first_index},
                 {"end_index", p.end_index},
                 {"done_index", o.done_index},
                 {"acked_index", o.acked_index},
                 {"codes_executed", o.done_index >= p.first_index ? o.done_index - p.first_index : 0},
                 {"job_started", o.job_started},
                 {"outcome", outcome},
                 {"pause_count", pauses.size()},
                 {"pauses", pauses},
                 {"faults", faults},
                 {"measured", {{"session_s", facts.session_s}, {"run_s", run_s ? json(*run_s) : json()}}}};
  if (!facts.resume_command.empty()) record["resume_command"] = facts.resume_command;
  return record;
}

std::string append_job_record(const std::string& path, const nlohmann::json& record) {
  namespace fs = std::filesystem;
  const fs::path file(path);
  if (file.has_parent_path()) {
    std::error_code ec;
    fs::create_directories(file.parent_path(), ec);
    if (ec) {
      return "job log " + path + " not written: cannot create its folder " +
             file.parent_path().string() + ": " + ec.message();
    }
  }
  // A string that is not UTF-8 (a file name, a message) is written with U+FFFD, never refused.
  const std::string line =
      record.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace) + "\n";
  const int fd = ::open(path.c_str(), O_WRONLY | O_APPEND | O_CREAT | O_CLOEXEC, 0644);
  if (fd < 0) return "job log " + path + " not written: cannot open it: " + std::strerror(errno);
  const ssize_t written = ::write(fd, line.data(), line.size());
  const int write_errno = errno;
  const bool closed = ::close(fd) == 0;
  const int close_errno = errno;
  if (written < 0) return "job log " + path + " not written: " + std::strerror(write_errno);
  if (static_cast<size_t>(written) != line.size()) {
    return "job log " + path + ": only " + std::to_string(written) + " of the record's " +
           std::to_string(line.size()) + " bytes were written (is the disk full?)";
  }
  if (!closed) return "job log " + path + ": closing it failed: " + std::strerror(close_errno);
  return "";
}

}  // namespace autoseal::sealsend
