#pragma once

#include <string>

namespace saki::core {

/// printf-style formatting into a std::string (any length), for messages that name values:
/// Format("%.3f m short of its target", e). The compiler checks the arguments against `fmt`.
[[gnu::format(printf, 1, 2)]] std::string Format(const char* fmt, ...);

}  // namespace saki::core
