/// @file
/// @brief A one-line progress bar on stderr, shown only on a terminal.
#pragma once

#include <unistd.h>

#include <cstdio>
#include <functional>
#include <string>

namespace nav4d::cli {

/// Returns a progress callback, or an empty function when quiet or stderr is not a terminal.
inline std::function<void(double)> make_progress(const std::string& label, bool quiet) {
  if (quiet || isatty(STDERR_FILENO) == 0) return {};
  return [label, last = -1](double f) mutable {
    const int pct = static_cast<int>(f * 100.0);
    if (pct == last) return;
    last = pct;
    const int filled = pct / 4;
    std::fprintf(stderr, "\r%s [%s%s] %3d%%", label.c_str(), std::string(static_cast<std::size_t>(filled), '#').c_str(),
                 std::string(static_cast<std::size_t>(25 - filled), ' ').c_str(), pct);
    if (pct >= 100) std::fprintf(stderr, "\n");
    std::fflush(stderr);
  };
}

}  // namespace nav4d::cli
