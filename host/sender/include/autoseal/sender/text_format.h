// printf-style formatting into a std::string, for the sender's and sealsend's messages: the
// compiler checks every format string against its arguments, and nothing is ever truncated.
#pragma once

#include <chrono>
#include <string>

namespace autoseal::sender {

__attribute__((format(printf, 1, 2))) std::string format(const char* fmt, ...);

// A duration in seconds, for "%.1f s" in messages.
inline double seconds_of(std::chrono::microseconds d) { return static_cast<double>(d.count()) / 1e6; }

}  // namespace autoseal::sender
