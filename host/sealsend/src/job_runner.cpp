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

}  // namespace

void run_job(SerialPort& port, const sender::Job& job, const sender::SessionOptions& options,
             Reporter& reporter, const RunnerOptions& runner,
             const std::function<void(const sender::StreamSession&)>& done) {
  asio::io_context io;
  asio::posix::stream_descriptor port_stream(io, ::dup(port.fd()));
  asio::steady_timer timer(io);
  asio::steady_timer drain_timer(io);
  asio::signal_set signals(io, SIGINT, SIGTERM, SIGHUP);
  signals.add(SIGUSR1);
  signals.add(SIGUSR2);

  sender::StreamSession* session_ptr = nullptr;
  bool stopping = false;
  std::function<void()> rearm;

  auto stop_when_flushed = [&](bool idle) {
    if (!stopping) {
      stopping = true;
      // Let the last frames (an ABORT) reach the port, then stop; bounded.
      drain_timer.expires_after(std::chrono::milliseconds(300));
      drain_timer.async_wait([&](const boost::system::error_code&) { io.stop(); });
    }
    if (idle) io.stop();
  };

  PortWriter writer(
      port_stream,
      [&](const std::string& why) {
        if (session_ptr) session_ptr->on_port_failed("write failed: " + why, Clock::now());
        if (rearm) rearm();
      },
      [&] {
        if (session_ptr && session_ptr->finished()) stop_when_flushed(true);
      });
  sender::StreamSession session(job, options, writer, reporter);
  session_ptr = &session;

  rearm = [&] {
    if (session.finished()) {
      timer.cancel();
      stop_when_flushed(writer.idle());
      return;
    }
    const sender::TimePoint deadline = session.next_deadline();
    timer.expires_at(deadline == sender::TimePoint::max() ? Clock::now() + std::chrono::hours(1)
                                                          : deadline);
    timer.async_wait([&](const boost::system::error_code& ec) {
      if (ec) return;  // re-armed or stopped
      session.service(Clock::now());
      rearm();
    });
  };

  std::array<uint8_t, 4096> buffer{};
  std::function<void()> read_more = [&] {
    port_stream.async_read_some(
        asio::buffer(buffer), [&](const boost::system::error_code& ec, size_t n) {
          if (ec) {
            if (ec == asio::error::operation_aborted) return;
            session.on_port_failed(ec == asio::error::eof ? "the port closed" : ec.message(),
                                   Clock::now());
            rearm();
            return;
          }
          session.on_bytes(std::span<const uint8_t>(buffer.data(), n), Clock::now());
          rearm();
          if (!session.finished()) read_more();
        });
  };

  std::function<void()> wait_signal = [&] {
    signals.async_wait([&](const boost::system::error_code& ec, int signal_number) {
      if (ec) return;
      const auto now = Clock::now();
      switch (signal_number) {
        case SIGUSR1:
          session.request_pause(now);
          break;
        case SIGUSR2:
          session.request_resume(now);
          break;
        default:
          reporter.info(std::string(strsignal(signal_number)) +
                        ": sending ABORT (interrupt again to stop waiting)");
          session.request_abort(now);
          break;
      }
      rearm();
      wait_signal();
    });
  };

  std::optional<TerminalKeys> keys;
  std::optional<asio::posix::stream_descriptor> keyboard;
  std::function<void()> wait_key;
  if (runner.keyboard) {
    keys.emplace();
    if (keys->active()) {
      keyboard.emplace(io, ::dup(STDIN_FILENO));
      wait_key = [&] {
        keyboard->async_wait(asio::posix::stream_descriptor::wait_read,
                             [&](const boost::system::error_code& ec) {
                               if (ec) return;
                               char key = 0;
                               if (::read(STDIN_FILENO, &key, 1) != 1) return;  // EOF: no keys
                               const auto now = Clock::now();
                               if (key == 'p' || key == ' ') {
                                 session.toggle_pause(now);
                               } else if (key == 'r') {
                                 session.request_resume(now);
                               } else if (key == 'q') {
                                 reporter.info("q: sending ABORT");
                                 session.request_abort(now);
                               }
                               rearm();
                               wait_key();
                             });
      };
      wait_key();
      reporter.info("keys: p or space pauses and resumes, q aborts (so does Ctrl-C)");
    }
  }

  session.begin(Clock::now());
  read_more();
  wait_signal();
  rearm();
  io.run();

  signals.cancel();
  keyboard.reset();
  keys.reset();
  done(session);
}

}  // namespace autoseal::sealsend
