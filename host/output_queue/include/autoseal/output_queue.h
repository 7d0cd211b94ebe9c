// Output that cannot stall the program producing it: text for a few file descriptors (stdout,
// stderr, a trace file) goes into one bounded in-memory queue, and a writer thread of the queue's
// own does the blocking write()s, in the order the text was queued. When the reader stalls (a
// paused pager, a terminal after Ctrl-S, a full log pipe) the queue fills and further lines are
// dropped and counted, so the caller (sealsend's I/O loop, sealsim's simulation loop) never waits.
//
// Why a writer thread and not non-blocking descriptors: O_NONBLOCK belongs to the open file
// description, which a terminal or pipe shares with the shell and the other programs on it (the
// pager, a `tee`); setting it on stdout would make their writes fail with EAGAIN. A thread keeps
// the descriptors as they are and confines the blocking to itself.
//
// The writer thread blocks every signal, so signals reach the program's own handlers; a write to a
// pipe whose reader is gone fails with EPIPE and the SIGPIPE it raises is taken off that thread
// (never delivered, whatever the process's SIGPIPE disposition), and that descriptor takes no more
// text: nothing the reader does can end the process. Nothing else may write to a descriptor while
// a queue writes to it (stdio buffers would interleave out of order).
#pragma once

#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <functional>
#include <mutex>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

namespace autoseal {

class OutputQueue {
 public:
  // Text written in place of dropped lines, once the queue has room again: `text(n)` for the n
  // lines dropped since the last note, one or more whole lines, to `fd`. Empty `text`: no note
  // (the count is still kept).
  struct GapNote {
    int fd = -1;
    std::function<std::string(uint64_t lines)> text;
  };

  // `capacity_bytes`: at most this much text waits unwritten (queued or being written) before
  // line() drops. Starts the writer thread.
  OutputQueue(size_t capacity_bytes, GapNote note);
  explicit OutputQueue(size_t capacity_bytes) : OutputQueue(capacity_bytes, GapNote{}) {}
  // close().
  ~OutputQueue();
  OutputQueue(const OutputQueue&) = delete;
  OutputQueue& operator=(const OutputQueue&) = delete;

  // One or more whole lines for `fd`; dropped and counted (one per newline, at least one) when they
  // do not fit. Never waits for the reader.
  void line(int fd, std::string_view text);
  // Text that is never dropped, queued beyond the bound: only for what is written once (sealsim's
  // pty path, a final summary, an error). Never waits for the reader.
  void keep(int fd, std::string_view text);
  // Text that only matters until the next one, such as a progress bar redrawn in place: replaces
  // the unwritten transient text of `fd`, if any, so only the newest waits. Never counted as
  // dropped, queued beyond the bound (one at a time per descriptor).
  void transient(int fd, std::string_view text);

  // Lines given to line() (and, on a descriptor that failed, to any call) that were not written.
  uint64_t dropped_lines() const;

  // Waits until everything queued has been written, or its descriptor has failed (the reader is
  // gone), then stops the writer thread. This is the one call that waits for the reader: make it
  // once the work that must not wait is over. Later calls return at once; text queued after it is
  // dropped.
  void close();

 private:
  struct Entry {
    int fd;
    std::string text;
    bool transient;
  };

  void write_entries();  // the writer thread
  void write_fully(const Entry& entry);
  // line() (`bounded`) and keep(): the gap note that is due, then `text`.
  void queue_text(int fd, std::string_view text, bool bounded);
  bool broken(int fd) const;                                 // caller holds mutex_
  void push(int fd, std::string_view text, bool transient);  // caller holds mutex_

  const size_t capacity_;
  const GapNote note_;
  mutable std::mutex mutex_;
  std::condition_variable wake_;
  std::deque<Entry> queue_;
  size_t unwritten_bytes_ = 0;  // queued, or taken by the writer and not yet written
  uint64_t dropped_ = 0;
  uint64_t dropped_since_note_ = 0;
  std::vector<int> broken_fds_;
  bool closing_ = false;  // close() was called
  bool stopped_ = false;  // the writer thread has finished
  std::thread writer_;
};

}  // namespace autoseal
