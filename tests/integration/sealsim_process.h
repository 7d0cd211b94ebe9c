// sealsim as a child process for the integration tests (stdout captured); killed and reaped on
// destruction whatever happened.
#pragma once

#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <string>
#include <vector>

namespace autoseal::testing {

// sealsim as a child process; killed and reaped on destruction whatever happened.
class SealsimProcess {
 public:
  explicit SealsimProcess(const std::vector<std::string>& args) {
    int out[2];
    if (pipe(out) != 0) return;
    pid_ = fork();
    if (pid_ == 0) {
      dup2(out[1], STDOUT_FILENO);
      close(out[0]);
      close(out[1]);
      std::vector<char*> argv;
      std::string exe = SEALSIM_PATH;
      argv.push_back(exe.data());
      std::vector<std::string> copy = args;
      for (std::string& a : copy) argv.push_back(a.data());
      argv.push_back(nullptr);
      execv(argv[0], argv.data());
      _exit(127);
    }
    close(out[1]);
    stdout_ = out[0];
  }
  ~SealsimProcess() {
    if (pid_ > 0 && !reaped_) {
      kill(pid_, SIGKILL);
      waitpid(pid_, nullptr, 0);
    }
    if (stdout_ >= 0) close(stdout_);
  }
  SealsimProcess(const SealsimProcess&) = delete;
  SealsimProcess& operator=(const SealsimProcess&) = delete;

  // The first line of stdout (the pty path), waiting at most `timeout`.
  std::string first_line(std::chrono::milliseconds timeout) {
    std::string line;
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < deadline) {
      pollfd p{stdout_, POLLIN, 0};
      if (poll(&p, 1, 50) <= 0) continue;
      char c;
      if (read(stdout_, &c, 1) != 1) break;
      if (c == '\n') return line;
      line += c;
    }
    return {};
  }

  // Waits for exit; -1 on timeout (the destructor kills it then).
  int wait_exit(std::chrono::milliseconds timeout) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < deadline) {
      drain_stdout();
      int status = 0;
      if (waitpid(pid_, &status, WNOHANG) == pid_) {
        reaped_ = true;
        drain_stdout();
        return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
      }
      usleep(10000);
    }
    return -1;
  }
  void terminate() { kill(pid_, SIGTERM); }
  const std::string& output() const { return output_; }

 private:
  void drain_stdout() {
    char buf[512];
    for (;;) {
      pollfd p{stdout_, POLLIN, 0};
      if (poll(&p, 1, 0) <= 0) return;
      const ssize_t n = read(stdout_, buf, sizeof buf);
      if (n <= 0) return;
      output_.append(buf, static_cast<size_t>(n));
    }
  }

  pid_t pid_ = -1;
  int stdout_ = -1;
  bool reaped_ = false;
  std::string output_;
};

}  // namespace autoseal::testing
