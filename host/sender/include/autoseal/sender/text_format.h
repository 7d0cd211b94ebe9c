// printf-style formatting into a std::string, for the sender's and sealsend's messages: the
// compiler checks every format string against its arguments, and nothing is ever truncated.
#pragma once

#include <string>

namespace autoseal::sender {

__attribute__((format(printf, 1, 2))) std::string format(const char* fmt, ...);

}  // namespace autoseal::sender
