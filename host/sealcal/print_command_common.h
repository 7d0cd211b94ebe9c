// What `sealcal mat` and `sealcal board` share: the output's kind from its name, and writing it.
#ifndef AUTOSEAL_SEALCAL_PRINT_COMMAND_COMMON_H
#define AUTOSEAL_SEALCAL_PRINT_COMMAND_COMMON_H

#include <algorithm>
#include <cctype>
#include <cstdarg>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <string>

#include "autoseal/atomic_write.h"
#include "commands.h"

namespace autoseal::sealcal {

enum class PrintFormat { kPng, kPdf };

inline constexpr const char* kPrintExitCodesHelp =
    "Exit codes:\n"
    "  0  written\n"
    "  2  usage: a bad option, or an output name not ending in .png or .pdf (nothing written)\n"
    "  7  cannot write the output (nothing left behind)";

// The format named by the output's extension (.png or .pdf, any case), or nothing.
inline std::optional<PrintFormat> print_format(const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char ch) { return std::tolower(ch); });
  if (ext == ".png") return PrintFormat::kPng;
  if (ext == ".pdf") return PrintFormat::kPdf;
  return std::nullopt;
}

// printf into a string.
__attribute__((format(printf, 1, 2))) inline std::string text(const char* format, ...) {
  char buffer[512];
  va_list args;
  va_start(args, format);
  std::vsnprintf(buffer, sizeof buffer, format, args);
  va_end(args);
  return buffer;
}

inline int usage_error(const char* command, const std::string& message) {
  std::fprintf(stderr, "sealcal %s: %s\n", command, message.c_str());
  return kUsage;
}

// Writes `bytes` to `path` atomically; on failure says why and returns kCannotWrite.
inline int write_output(const char* command, const std::filesystem::path& path, const std::string& bytes) {
  try {
    write_file_atomically(path, bytes);
  } catch (const OutputFileError& e) {
    std::fprintf(stderr, "sealcal %s: %s\n", command, e.what());
    return kCannotWrite;
  }
  return kOk;
}

}  // namespace autoseal::sealcal

#endif  // AUTOSEAL_SEALCAL_PRINT_COMMAND_COMMON_H
