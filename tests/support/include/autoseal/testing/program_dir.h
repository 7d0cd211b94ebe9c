// A test's own folder for running a program as the user does: a fresh directory under the system's
// temp folder named by the process and the running test (removed at the end), the program run by
// the shell with its stdout and stderr caught in files there, and those files read back.
#ifndef AUTOSEAL_TESTING_PROGRAM_DIR_H
#define AUTOSEAL_TESTING_PROGRAM_DIR_H

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace autoseal::testing {

class ProgramDir {
 public:
  // `prefix` names the test file's folders, e.g. "sealpath_cli".
  explicit ProgramDir(const std::string& prefix)
      : dir_(std::filesystem::temp_directory_path() /
             (prefix + "_" + std::to_string(::getpid()) + "_" +
              ::testing::UnitTest::GetInstance()->current_test_info()->name())) {
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
  }
  ~ProgramDir() { std::filesystem::remove_all(dir_); }
  ProgramDir(const ProgramDir&) = delete;
  ProgramDir& operator=(const ProgramDir&) = delete;

  const std::filesystem::path& path() const { return dir_; }
  std::string file(const std::string& name) const { return (dir_ / name).string(); }

  // Runs `program args` (a shell command line); its output goes to the files "stdout" and "stderr".
  // Returns the exit code, -1 if it did not exit.
  int run(const std::string& program, const std::string& args) const {
    const std::string command = program + " " + args + " >" + file("stdout") + " 2>" + file("stderr");
    const int status = std::system(command.c_str());
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }

  // A file of the folder, byte for byte ("" if it is not there).
  std::string read(const std::string& name) const {
    std::ifstream in(dir_ / name, std::ios::binary);
    std::ostringstream bytes;
    bytes << in.rdbuf();
    return bytes.str();
  }

 private:
  std::filesystem::path dir_;
};

}  // namespace autoseal::testing

#endif  // AUTOSEAL_TESTING_PROGRAM_DIR_H
