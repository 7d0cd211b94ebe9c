// Child processes for the integration tests: spawn with output to a file, wait with a timeout,
// and always kill and reap in the destructor, so no test leaves a process behind.
#pragma once

#include <fcntl.h>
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

}  // namespace autoseal::sender::testing
