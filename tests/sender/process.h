// Child processes for the integration tests: spawn with output to a file (or to pipes read only
// when the test says), wait with a timeout, and always kill and reap in the destructor, so no test
// leaves a process behind.
#pragma once

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

namespace autoseal::sender::testing {

class Child {
 public:
  // Runs argv[0] with stdout and stderr into `output_path` (stderr into `error_path` if given).
  Child(const std::vector<std::string>& argv, std::string output_path, std::string error_path = "")
      : output_path_(std::move(output_path)), error_path_(std::move(error_path)) {
    pid_ = ::fork();
    if (pid_ < 0) throw std::runtime_error("fork failed");
    if (pid_ == 0) {
      ::setpgid(0, 0);  // own process group: the test's terminal signals never reach it
      const int out = ::open(output_path_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      const int err = error_path_.empty()
                          ? out
                          : ::open(error_path_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      const int null_in = ::open("/dev/null", O_RDONLY);
      ::dup2(null_in, 0);
      ::dup2(out, 1);
      ::dup2(err, 2);
      std::vector<char*> args;
      for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
      args.push_back(nullptr);
      ::execv(args[0], args.data());
      ::_exit(127);
    }
  }
  ~Child() {
    if (pid_ > 0 && !status_) {
      ::kill(pid_, SIGCONT);
      ::kill(pid_, SIGKILL);
      int status = 0;
      ::waitpid(pid_, &status, 0);
    }
  }
  Child(const Child&) = delete;
  Child& operator=(const Child&) = delete;

  pid_t pid() const { return pid_; }
  void signal(int sig) const {
    if (!status_) ::kill(pid_, sig);
  }

  // Exit code (128 + signal when killed), or nullopt on timeout (the child is then killed).
  std::optional<int> wait(std::chrono::milliseconds timeout) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (!status_) {
      int status = 0;
      const pid_t r = ::waitpid(pid_, &status, WNOHANG);
      if (r == pid_) {
        status_ = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
        break;
      }
      if (std::chrono::steady_clock::now() >= deadline) {
        ::kill(pid_, SIGKILL);
        ::waitpid(pid_, &status, 0);
        status_ = -1;
        return std::nullopt;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    if (*status_ == -1) return std::nullopt;
    return status_;
  }
  bool running() {
    if (status_) return false;
    int status = 0;
    const pid_t r = ::waitpid(pid_, &status, WNOHANG);
    if (r == pid_) {
      status_ = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
      return false;
    }
    return true;
  }

  std::string output() const { return read_file(output_path_); }
  std::string errors() const { return error_path_.empty() ? "" : read_file(error_path_); }

  static std::string read_file(const std::string& path) {
    std::ifstream in(path);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  }

 private:
  pid_t pid_ = -1;
  std::string output_path_;
  std::string error_path_;
  std::optional<int> status_;
};

// Runs argv[0] with stdout and stderr each into a pipe of its own that holds `pipe_bytes` (one
// page at least) and that nobody reads until read_to_end(): a reader who stopped reading.
class UnreadPipesChild {
 public:
  UnreadPipesChild(const std::vector<std::string>& argv, int pipe_bytes) {
    int out[2], err[2];
    if (::pipe2(out, O_CLOEXEC) != 0 || ::pipe2(err, O_CLOEXEC) != 0) {
      throw std::runtime_error("pipe failed");
    }
    for (int fd : {out[1], err[1]}) {
      if (::fcntl(fd, F_SETPIPE_SZ, pipe_bytes) < 0) throw std::runtime_error("F_SETPIPE_SZ failed");
    }
    pid_ = ::fork();
    if (pid_ < 0) throw std::runtime_error("fork failed");
    if (pid_ == 0) {
      ::setpgid(0, 0);
      const int null_in = ::open("/dev/null", O_RDONLY);
      ::dup2(null_in, 0);
      ::dup2(out[1], 1);
      ::dup2(err[1], 2);
      std::vector<char*> args;
      for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
      args.push_back(nullptr);
      ::execv(args[0], args.data());
      ::_exit(127);
    }
    ::close(out[1]);
    ::close(err[1]);
    out_fd_ = out[0];
    err_fd_ = err[0];
  }
  ~UnreadPipesChild() {
    if (pid_ > 0 && !status_) {
      ::kill(pid_, SIGKILL);
      int status = 0;
      ::waitpid(pid_, &status, 0);
    }
    if (out_fd_ >= 0) ::close(out_fd_);
    if (err_fd_ >= 0) ::close(err_fd_);
  }
  UnreadPipesChild(const UnreadPipesChild&) = delete;
  UnreadPipesChild& operator=(const UnreadPipesChild&) = delete;

  bool running() {
    if (status_) return false;
    int status = 0;
    if (::waitpid(pid_, &status, WNOHANG) == pid_) {
      status_ = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
      return false;
    }
    return true;
  }

  // Reads both pipes until both end and the child exits: its exit code, or nullopt when that
  // takes longer than `timeout` (the child is then killed).
  std::optional<int> read_to_end(std::chrono::milliseconds timeout) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (out_fd_ >= 0 || err_fd_ >= 0) {
      if (std::chrono::steady_clock::now() >= deadline) return kill_now();
      pollfd fds[2] = {{out_fd_, POLLIN, 0}, {err_fd_, POLLIN, 0}};
      if (::poll(fds, 2, 100) <= 0) continue;
      drain(fds[0], out_fd_, out_);
      drain(fds[1], err_fd_, err_);
    }
    while (running()) {
      if (std::chrono::steady_clock::now() >= deadline) return kill_now();
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    return status_;
  }
  const std::string& out() const { return out_; }
  const std::string& err() const { return err_; }

 private:
  static void drain(const pollfd& p, int& fd, std::string& text) {
    if (fd < 0 || p.revents == 0) return;
    char buffer[4096];
    const ssize_t n = ::read(fd, buffer, sizeof buffer);
    if (n > 0) {
      text.append(buffer, static_cast<size_t>(n));
      return;
    }
    ::close(fd);
    fd = -1;
  }
  std::optional<int> kill_now() {
    ::kill(pid_, SIGKILL);
    int status = 0;
    ::waitpid(pid_, &status, 0);
    status_ = -1;
    return std::nullopt;
  }

  pid_t pid_ = -1;
  int out_fd_ = -1;
  int err_fd_ = -1;
  std::string out_;
  std::string err_;
  std::optional<int> status_;
};

}  // namespace autoseal::sender::testing
