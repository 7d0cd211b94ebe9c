// The event loop that drives the sender's sessions over the port (job_runner.h).
#include "job_runner.h"

#include <signal.h>
#include <termios.h>
#include <unistd.h>

#include <array>
#include <boost/asio/io_context.hpp>
#include <boost/asio/posix/stream_descriptor.hpp>
#include <boost/asio/signal_set.hpp>
#include <boost/asio/steady_timer.hpp>
#include <boost/asio/write.hpp>
#include <chrono>
#include <optional>
#include <string>
#include <vector>

namespace autoseal::sealsend {

namespace asio = boost::asio;
using sender::Clock;

namespace {

// Queues the session's frames and writes them to the port one batch at a time.
class PortWriter : public sender::LinkWriter {
 public:
  PortWriter(asio::posix::stream_descriptor& port, std::function<void(const std::string&)> on_error,
             std::function<void()> on_idle)
      : port_(port), on_error_(std::move(on_error)), on_idle_(std::move(on_idle)) {}

  void write(std::span<const uint8_t> bytes) override {
    queued_.insert(queued_.end(), bytes.begin(), bytes.end());
    if (!writing_) start();
  }
  bool idle() const { return !writing_ && queued_.empty(); }

 private:
  void start() {
    writing_ = true;
    writing_buffer_.swap(queued_);
    queued_.clear();
    asio::async_write(port_, asio::buffer(writing_buffer_),
                      [this](const boost::system::error_code& ec, size_t) {
                        writing_ = false;
                        writing_buffer_.clear();
                        if (ec) {
                          if (ec != asio::error::operation_aborted) on_error_(ec.message());
                          return;
                        }
                        if (!queued_.empty()) {
                          start();
                        } else {
                          on_idle_();
                        }
                      });
  }

  asio::posix::stream_descriptor& port_;
  std::function<void(const std::string&)> on_error_;
  std::function<void()> on_idle_;
  std::vector<uint8_t> queued_;
  std::vector<uint8_t> writing_buffer_;
  bool writing_ = false;
};

// Single keys from the terminal without Enter or echo; Ctrl-C still raises SIGINT. Restored on
// destruction (every exit path of run_job).
class TerminalKeys {
 public:
  TerminalKeys() {
    if (::tcgetattr(STDIN_FILENO, &saved_) != 0) return;
    termios raw = saved_;
    raw.c_lflag &= ~static_cast<tcflag_t>(ICANON | ECHO);
    raw.c_cc[VMIN] = 1;
    raw.c_cc[VTIME] = 0;
    active_ = ::tcsetattr(STDIN_FILENO, TCSANOW, &raw) == 0;
  }
  ~TerminalKeys() {
    if (active_) ::tcsetattr(STDIN_FILENO, TCSANOW, &saved_);
  }
  TerminalKeys(const TerminalKeys&) = delete;
  TerminalKeys& operator=(const TerminalKeys&) = delete;
  bool active() const { return active_; }

 private:
  termios saved_{};
  bool active_ = false;
};


// One Boost.Asio loop around one session: bytes from the port, the session's deadlines, the
// signals and the keys; `after` runs after every event the session saw.
template <typename Session>
class SessionLoop {
 public:
  SessionLoop(SerialPort& port, Reporter& reporter)
      : port_stream_(io_, ::dup(port.fd())),
        timer_(io_),
        drain_timer_(io_),
        signals_(io_, SIGINT, SIGTERM, SIGHUP),
        reporter_(reporter),
        writer_(
            port_stream_,
            [this](const std::string& why) {
              if (session_) session_->on_port_failed("write failed: " + why, Clock::now());
              rearm();
            },
            [this] {
              if (session_ && session_->finished()) stop_when_flushed(true);
            }) {
    signals_.add(SIGUSR1);
    signals_.add(SIGUSR2);
  }

  PortWriter& writer() { return writer_; }

  // `on_key` gets the bytes typed; `after` runs after every event.
  void run(Session& session, bool keyboard, const std::string& keys_help,
           const std::function<void(std::string_view, sender::TimePoint)>& on_key,
           const std::function<void(sender::TimePoint)>& after) {
    session_ = &session;
    after_ = after;
    std::optional<TerminalKeys> keys;
    std::optional<asio::posix::stream_descriptor> keyboard_stream;
    std::function<void()> wait_key;
    if (keyboard) {
      keys.emplace();
      if (keys->active()) {
        keyboard_stream.emplace(io_, ::dup(STDIN_FILENO));
        wait_key = [&] {
          keyboard_stream->async_wait(asio::posix::stream_descriptor::wait_read,
                                      [&](const boost::system::error_code& ec) {
                                        if (ec) return;
                                        char typed[16];
                                        const ssize_t n = ::read(STDIN_FILENO, typed, sizeof typed);
                                        if (n <= 0) return;  // EOF: no more keys
                                        const auto now = Clock::now();
                                        on_key(std::string_view(typed, static_cast<size_t>(n)), now);
                                        event_done(now);
                                        wait_key();
                                      });
        };
        wait_key();
        if (!keys_help.empty()) reporter_.info(keys_help);
      }
    }
    session.begin(Clock::now());
    read_more();
    wait_signal();
    event_done(Clock::now());
    io_.run();
    signals_.cancel();
    keyboard_stream.reset();
    keys.reset();
  }

 private:
  void stop_when_flushed(bool idle) {
    if (!stopping_) {
      stopping_ = true;
      // Let the last frames (an ABORT) reach the port, then stop; bounded.
      drain_timer_.expires_after(std::chrono::milliseconds(300));
      drain_timer_.async_wait([this](const boost::system::error_code&) { io_.stop(); });
    }
    if (idle) io_.stop();
  }

  void event_done(sender::TimePoint now) {
    if (after_ && !session_->finished()) after_(now);
    rearm();
  }

  void rearm() {
    if (session_ == nullptr) return;
    if (session_->finished()) {
      timer_.cancel();
      stop_when_flushed(writer_.idle());
      return;
    }
    const sender::TimePoint deadline = session_->next_deadline();
    timer_.expires_at(deadline == sender::TimePoint::max() ? Clock::now() + std::chrono::hours(1)
                                                           : deadline);
    timer_.async_wait([this](const boost::system::error_code& ec) {
      if (ec) return;  // re-armed or stopped
      const auto now = Clock::now();
      session_->service(now);
      event_done(now);
    });
  }

  void read_more() {
    port_stream_.async_read_some(
        asio::buffer(buffer_), [this](const boost::system::error_code& ec, size_t n) {
          if (ec) {
            if (ec == asio::error::operation_aborted) return;
            session_->on_port_failed(ec == asio::error::eof ? "the port closed" : ec.message(),
                                     Clock::now());
            rearm();
            return;
          }
          const auto now = Clock::now();
          session_->on_bytes(std::span<const uint8_t>(buffer_.data(), n), now);
          event_done(now);
          if (!session_->finished()) read_more();
        });
  }

  void wait_signal() {
    signals_.async_wait([this](const boost::system::error_code& ec, int signal_number) {
      if (ec) return;
      const auto now = Clock::now();
      if (signal_number == SIGUSR1 || signal_number == SIGUSR2) {
        if constexpr (requires { session_->request_pause(now); }) {
          if (signal_number == SIGUSR1) {
            session_->request_pause(now);
          } else {
            session_->request_resume(now);
          }
        }
      } else {
        reporter_.info(std::string(strsignal(signal_number)) +
                       ": sending ABORT (interrupt again to stop waiting)");
        session_->request_abort(now);
      }
      event_done(now);
      wait_signal();
    });
  }

  asio::io_context io_;
  asio::posix::stream_descriptor port_stream_;
  asio::steady_timer timer_;
  asio::steady_timer drain_timer_;
  asio::signal_set signals_;
  Reporter& reporter_;
  PortWriter writer_;
  Session* session_ = nullptr;
  std::function<void(sender::TimePoint)> after_;
  std::array<uint8_t, 4096> buffer_{};
  bool stopping_ = false;
};

// Passes every report of a session on to the reporter, then to a watcher.
class ObserverPair : public sender::SessionObserver {
 public:
  ObserverPair(sender::SessionObserver& first, sender::SessionObserver& second)
      : first_(first), second_(second) {}
  void on_frame_sent(uint8_t type, uint8_t seq, std::span<const uint8_t> wire) override {
    first_.on_frame_sent(type, seq, wire);
    second_.on_frame_sent(type, seq, wire);
  }
  void on_frame_received(uint8_t type, uint8_t seq, std::span<const uint8_t> wire) override {
    first_.on_frame_received(type, seq, wire);
    second_.on_frame_received(type, seq, wire);
  }
  void on_invalid_frame(const char* problem, std::span<const uint8_t> wire) override {
    first_.on_invalid_frame(problem, wire);
    second_.on_invalid_frame(problem, wire);
  }
  void on_hello(const HelloMsg& hello) override {
    first_.on_hello(hello);
    second_.on_hello(hello);
  }
  void on_status(const StatusMsg& status) override {
    first_.on_status(status);
    second_.on_status(status);
  }
  void on_progress(const sender::Progress& progress) override {
    first_.on_progress(progress);
    second_.on_progress(progress);
  }
  void on_notice(sender::Severity severity, const char* kind, const std::string& text) override {
    first_.on_notice(severity, kind, text);
    second_.on_notice(severity, kind, text);
  }
  void on_finished(const sender::Outcome& outcome) override {
    first_.on_finished(outcome);
    second_.on_finished(outcome);
  }

 private:
  sender::SessionObserver& first_;
  sender::SessionObserver& second_;
};

}  // namespace

void run_job(SerialPort& port, const sender::Job& job, const sender::SessionOptions& options,
             Reporter& reporter, const RunnerOptions& runner,
             const std::function<void(const sender::StreamSession&)>& done) {
  SessionLoop<sender::StreamSession> loop(port, reporter);
  sender::SessionObserver no_watcher;
  ObserverPair both(reporter, runner.job_watcher != nullptr ? *runner.job_watcher : no_watcher);
  sender::StreamSession session(job, options, loop.writer(), both);
  loop.run(
      session, runner.keyboard, "keys: p or space pauses and resumes, q aborts (so does Ctrl-C)",
      [&](std::string_view keys, sender::TimePoint now) {
        for (const char key : keys) {
          if (key == 'p' || key == ' ') {
            session.toggle_pause(now);
          } else if (key == 'r') {
            session.request_resume(now);
          } else if (key == 'q') {
            reporter.info("q: sending ABORT");
            session.request_abort(now);
          }
        }
      },
      {});
  done(session);
}

MachineRun run_machine(SerialPort& port, const sender::MachineOptions& options,
                       sender::SessionObserver& observer, Reporter& reporter,
                       const RunnerOptions& runner, const MachineHooks& hooks) {
  SessionLoop<sender::MachineSession> loop(port, reporter);
  sender::MachineSession session(options, loop.writer(), observer);
  loop.run(
      session, runner.keyboard && hooks.on_keys != nullptr, "",
      [&](std::string_view keys, sender::TimePoint now) {
        if (hooks.on_keys) hooks.on_keys(session, keys, now);
      },
      [&](sender::TimePoint now) {
        if (session.idle() && hooks.when_idle) hooks.when_idle(session, now);
        if (hooks.after_event) hooks.after_event(session);
      });
  MachineRun run;
  run.outcome = session.outcome();
  run.hello = session.hello();
  run.status = session.last_status();
  if (run.hello) {
    for (uint8_t id = 0; id < run.hello->settings_count; ++id) run.settings.push_back(session.setting(id));
  }
  run.next_seq = session.next_seq();
  return run;
}

}  // namespace autoseal::sealsend
