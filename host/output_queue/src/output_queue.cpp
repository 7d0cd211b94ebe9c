// The bounded output queue and its writer thread (see output_queue.h for why a thread).
#include "autoseal/output_queue.h"

#include <errno.h>
#include <pthread.h>
#include <signal.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <utility>

namespace autoseal {

namespace {

uint64_t count_lines(std::string_view text) {
  const auto n = static_cast<uint64_t>(std::count(text.begin(), text.end(), '\n'));
  return std::max<uint64_t>(n, 1);
}

}  // namespace

OutputQueue::OutputQueue(size_t capacity_bytes, GapNote note)
    : capacity_(capacity_bytes), note_(std::move(note)) {
  writer_ = std::thread([this] { write_entries(); });
}

OutputQueue::~OutputQueue() { close(); }

bool OutputQueue::broken(int fd) const {
  return std::find(broken_fds_.begin(), broken_fds_.end(), fd) != broken_fds_.end();
}

void OutputQueue::push(int fd, std::string_view text, bool transient) {
  queue_.push_back({fd, std::string(text), transient});
  unwritten_bytes_ += text.size();
  wake_.notify_one();
}

void OutputQueue::queue_text(int fd, std::string_view text, bool bounded) {
  if (text.empty()) return;
  std::lock_guard lock(mutex_);
  if (stopped_ || broken(fd)) {
    dropped_ += count_lines(text);
    return;
  }
  // A due gap note goes first, so it needs room too: a line that would fit only without it is
  // dropped with the others until both fit.
  std::string note;
  if (dropped_since_note_ != 0 && note_.text && !broken(note_.fd)) {
    note = note_.text(dropped_since_note_);
  }
  if (bounded && unwritten_bytes_ + note.size() + text.size() > capacity_) {
    const uint64_t lines = count_lines(text);
    dropped_ += lines;
    dropped_since_note_ += lines;
    return;
  }
  if (!note.empty()) push(note_.fd, note, false);
  dropped_since_note_ = 0;
  push(fd, text, false);
}

void OutputQueue::line(int fd, std::string_view text) { queue_text(fd, text, true); }

void OutputQueue::keep(int fd, std::string_view text) { queue_text(fd, text, false); }

void OutputQueue::transient(int fd, std::string_view text) {
  std::lock_guard lock(mutex_);
  if (stopped_ || broken(fd)) return;
  const auto old = std::find_if(queue_.begin(), queue_.end(),
                                [fd](const Entry& e) { return e.transient && e.fd == fd; });
  if (old != queue_.end()) {
    unwritten_bytes_ -= old->text.size();
    queue_.erase(old);
  }
  if (!text.empty()) push(fd, text, true);
}

uint64_t OutputQueue::dropped_lines() const {
  std::lock_guard lock(mutex_);
  return dropped_;
}

void OutputQueue::close() {
  {
    std::lock_guard lock(mutex_);
    closing_ = true;
    wake_.notify_one();
  }
  if (writer_.joinable()) writer_.join();
}

void OutputQueue::write_fully(const Entry& entry) {
  const int fd = entry.fd;
  const std::string& text = entry.text;
  size_t done = 0;
  while (done < text.size()) {
    const ssize_t n = ::write(fd, text.data() + done, text.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      if (errno == EPIPE) {
        // The SIGPIPE of this write is pending on this thread, where every signal is blocked:
        // take it, so it is never delivered.
        sigset_t pipe_signal;
        sigemptyset(&pipe_signal);
        sigaddset(&pipe_signal, SIGPIPE);
        const timespec now{0, 0};
        ::sigtimedwait(&pipe_signal, nullptr, &now);
      }
      std::lock_guard lock(mutex_);
      unwritten_bytes_ -= text.size() - done;
      broken_fds_.push_back(fd);
      if (!entry.transient) dropped_ += count_lines(std::string_view(text).substr(done));
      return;
    }
    done += static_cast<size_t>(n);
    std::lock_guard lock(mutex_);
    unwritten_bytes_ -= static_cast<size_t>(n);
  }
}

void OutputQueue::write_entries() {
  sigset_t all;
  sigfillset(&all);
  pthread_sigmask(SIG_BLOCK, &all, nullptr);
  std::unique_lock lock(mutex_);
  for (;;) {
    wake_.wait(lock, [this] { return !queue_.empty() || closing_; });
    if (queue_.empty()) break;  // closing, and everything is written
    Entry entry = std::move(queue_.front());
    queue_.pop_front();
    if (broken(entry.fd)) {
      unwritten_bytes_ -= entry.text.size();
      if (!entry.transient) dropped_ += count_lines(entry.text);
      continue;
    }
    lock.unlock();
    write_fully(entry);
    lock.lock();
  }
  stopped_ = true;
}

}  // namespace autoseal
