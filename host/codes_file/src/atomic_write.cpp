#include "autoseal/atomic_write.h"

#include <cerrno>
#include <cstring>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

namespace autoseal {

namespace {

std::string errno_text(int error) { return std::strerror(error); }

}  // namespace

OutputFileError::OutputFileError(std::filesystem::path path, const std::string& reason)
    : std::runtime_error("cannot write " + path.string() + ": " + reason), path_(std::move(path)) {}

void write_file_atomically(const std::filesystem::path& path, std::string_view content) {
  if (path.empty()) {
    throw OutputFileError(path, "empty file name");
  }
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    throw OutputFileError(path, "it is a directory");
  }
  const std::filesystem::path directory =
      path.has_parent_path() ? path.parent_path() : std::filesystem::path(".");
  std::string temp_name = (directory / ("." + path.filename().string() + ".XXXXXX")).string();
  const int fd = ::mkstemp(temp_name.data());
  if (fd < 0) {
    throw OutputFileError(path, errno_text(errno));
  }
  auto fail = [&](int error) {
    ::close(fd);
    ::unlink(temp_name.c_str());
    throw OutputFileError(path, errno_text(error));
  };
  const char* data = content.data();
  size_t left = content.size();
  while (left > 0) {
    const ssize_t written = ::write(fd, data, left);
    if (written < 0) {
      if (errno == EINTR) {
        continue;
      }
      fail(errno);
    }
    data += written;
    left -= static_cast<size_t>(written);
  }
  if (::fchmod(fd, 0644) != 0 || ::fsync(fd) != 0) {
    fail(errno);
  }
  if (::close(fd) != 0) {
    const int error = errno;
    ::unlink(temp_name.c_str());
    throw OutputFileError(path, errno_text(error));
  }
  if (::rename(temp_name.c_str(), path.c_str()) != 0) {
    const int error = errno;
    ::unlink(temp_name.c_str());
    throw OutputFileError(path, errno_text(error));
  }
}

}  // namespace autoseal
