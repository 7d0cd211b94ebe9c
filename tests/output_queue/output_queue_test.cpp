// The bounded output queue against real pipes. A pipe filled to the brim before the queue writes
// to it stands for a reader who stopped reading: the writer thread cannot write a byte, so what the
// queue keeps and drops does not depend on the threads' timing.
#include "autoseal/output_queue.h"

#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <string>
#include <thread>

namespace autoseal {
namespace {

class Pipe {
 public:
  Pipe() {
    if (::pipe(fds_) != 0) throw std::runtime_error("pipe failed");
  }
  ~Pipe() {
    close_read();
    close_write();
  }
  int read_fd() const { return fds_[0]; }
  int write_fd() const { return fds_[1]; }
  void close_read() {
    if (fds_[0] >= 0) ::close(fds_[0]);
    fds_[0] = -1;
  }
  void close_write() {
    if (fds_[1] >= 0) ::close(fds_[1]);
    fds_[1] = -1;
  }
  // Writes bytes until the pipe holds no more; returns how many.
  size_t fill() {
    ::fcntl(fds_[1], F_SETPIPE_SZ, 4096);
    const int flags = ::fcntl(fds_[1], F_GETFL);
    ::fcntl(fds_[1], F_SETFL, flags | O_NONBLOCK);
    size_t n = 0;
    while (::write(fds_[1], "f", 1) == 1) ++n;
    ::fcntl(fds_[1], F_SETFL, flags);
    return n;
  }
  // Everything until end of file (the write end closed).
  std::string read_all() {
    std::string text;
    char buffer[4096];
    for (;;) {
      const ssize_t n = ::read(fds_[0], buffer, sizeof buffer);
      if (n <= 0) break;
      text.append(buffer, static_cast<size_t>(n));
    }
    return text;
  }

 private:
  int fds_[2] = {-1, -1};
};

TEST(OutputQueue, DeliversEverythingInOrderAndFlushesAtClose) {
  Pipe pipe;
  std::string expected;
  {
    OutputQueue out(1 << 20);
    for (int i = 0; i < 2000; ++i) {
      const std::string text = "line " + std::to_string(i) + "\n";
      if (i % 7 == 0) {
        out.keep(pipe.write_fd(), text);
      } else {
        out.line(pipe.write_fd(), text);
      }
      expected += text;
    }
    std::string read;
    std::thread reader([&] { read = pipe.read_all(); });
    out.close();  // returns only once everything is in the pipe
    EXPECT_EQ(out.dropped_lines(), 0u);
    pipe.close_write();
    reader.join();
    EXPECT_EQ(read, expected);
  }
}

TEST(OutputQueue, AStalledReaderMakesItDropAndCountLinesThenANoteMarksTheGap) {
  Pipe pipe;
  const size_t prefill = pipe.fill();
  OutputQueue out(100, {pipe.write_fd(), [](uint64_t n) { return std::to_string(n) + " dropped\n"; }});
  const std::string a(39, 'a'), b(39, 'b'), c(39, 'c');
  out.line(pipe.write_fd(), a + "\n");           // 40 bytes waiting
  out.line(pipe.write_fd(), b + "\n");           // 80
  out.line(pipe.write_fd(), c + "\n");           // 120 > 100: dropped
  out.line(pipe.write_fd(), "d1\nd2\nd3\nd4\n");  // 80 + note 10 + 12 > 100: dropped, 4 lines
  EXPECT_EQ(out.dropped_lines(), 5u);
  out.line(pipe.write_fd(), "e\n");     // note "5 dropped\n" (10) + 2 = 92: both fit
  out.line(pipe.write_fd(), "f\n");     // 94
  out.keep(pipe.write_fd(), "summary: the end\n");  // kept beyond the bound
  out.line(pipe.write_fd(), std::string(10, 'g') + "\n");  // 111 + 11 > 100: dropped
  EXPECT_EQ(out.dropped_lines(), 6u);

  std::string read;
  std::thread reader([&] { read = pipe.read_all(); });
  out.close();
  pipe.close_write();
  reader.join();
  EXPECT_EQ(read, std::string(prefill, 'f') + a + "\n" + b + "\n5 dropped\ne\nf\nsummary: the end\n");
  EXPECT_EQ(out.dropped_lines(), 6u) << "the last gap has no note: nothing came after it";
}

TEST(OutputQueue, TransientTextKeepsOnlyTheNewestAndIsNeverCountedAsDropped) {
  Pipe pipe;
  const size_t prefill = pipe.fill();
  OutputQueue out(64);
  out.line(pipe.write_fd(), "first line\n");
  for (int i = 0; i < 100; ++i) out.transient(pipe.write_fd(), "\rbar " + std::to_string(i));
  out.line(pipe.write_fd(), "\nsecond line\n");
  out.transient(pipe.write_fd(), "\rbar last");
  std::string read;
  std::thread reader([&] { read = pipe.read_all(); });
  out.close();
  pipe.close_write();
  reader.join();
  EXPECT_EQ(read, std::string(prefill, 'f') + "first line\n\nsecond line\n\rbar last");
  EXPECT_EQ(out.dropped_lines(), 0u);
}

TEST(OutputQueue, AReaderThatIsGoneNeitherBlocksNorEndsTheProcess) {
  // The default disposition: were the writer's SIGPIPE delivered, this test program would die.
  struct sigaction previous{};
  struct sigaction default_action{};
  default_action.sa_handler = SIG_DFL;
  ::sigaction(SIGPIPE, &default_action, &previous);
  Pipe pipe;
  pipe.close_read();
  {
    OutputQueue out(1 << 16);
    out.line(pipe.write_fd(), "one\n");
    out.line(pipe.write_fd(), "two\nthree\n");
    out.keep(pipe.write_fd(), "summary\n");
    out.transient(pipe.write_fd(), "\rbar");
    out.close();
    EXPECT_EQ(out.dropped_lines(), 4u);
    out.line(pipe.write_fd(), "after close\n");
    EXPECT_EQ(out.dropped_lines(), 5u);
  }
  ::sigaction(SIGPIPE, &previous, nullptr);
}

TEST(OutputQueue, TextOnTwoDescriptorsKeepsOneOrder) {
  // stdout and stderr into one pipe (as with 2>&1): the lines arrive as they were queued.
  Pipe pipe;
  const int second = ::dup(pipe.write_fd());
  std::string expected;
  {
    OutputQueue out(1 << 20);
    for (int i = 0; i < 500; ++i) {
      const std::string text = std::to_string(i) + (i % 2 ? " out\n" : " err\n");
      out.line(i % 2 ? pipe.write_fd() : second, text);
      expected += text;
    }
    std::string read;
    std::thread reader([&] { read = pipe.read_all(); });
    out.close();
    ::close(second);
    pipe.close_write();
    reader.join();
    EXPECT_EQ(read, expected);
  }
}

}  // namespace
}  // namespace autoseal
