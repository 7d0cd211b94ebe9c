#include "autoseal/sender/text_format.h"

#include <cstdarg>
#include <cstdio>

namespace autoseal::sender {

std::string format(const char* fmt, ...) {
  va_list args;
  va_start(args, fmt);
  va_list again;
  va_copy(again, args);
  const int size = std::vsnprintf(nullptr, 0, fmt, args);
  va_end(args);
  std::string text;
  if (size > 0) {
    text.resize(static_cast<size_t>(size) + 1);
    std::vsnprintf(text.data(), text.size(), fmt, again);
    text.resize(static_cast<size_t>(size));
  }
  va_end(again);
  return text;
}

}  // namespace autoseal::sender
