// Writes a whole file so that readers see either the old file or the complete new one, never a part.
#ifndef AUTOSEAL_ATOMIC_WRITE_H
#define AUTOSEAL_ATOMIC_WRITE_H

#include <filesystem>
#include <stdexcept>
#include <string>
#include <string_view>

namespace autoseal {

// Why an output file could not be written; what() names the file and the system's reason.
class OutputFileError : public std::runtime_error {
 public:
  OutputFileError(std::filesystem::path path, const std::string& reason);
  const std::filesystem::path& path() const noexcept { return path_; }

 private:
  std::filesystem::path path_;
};

// Writes `content` to a temporary file beside `path`, flushes it to disk and renames it over `path`.
// On any failure the temporary file is removed, `path` is left untouched and OutputFileError is thrown.
void write_file_atomically(const std::filesystem::path& path, std::string_view content);

}  // namespace autoseal

#endif  // AUTOSEAL_ATOMIC_WRITE_H
