/// @file
/// @brief The cold figure of a benchmark: the nav4d command as a user calls it, a fresh process
/// per call, with its own reported time read back from the JSON it writes.
#pragma once

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "nav4d/core/statistics.hpp"

namespace nav4d::bench {

/// The nav4d executable of this build (NAV4D_CLI, or the path CMake gave at build time).
inline std::filesystem::path nav4d_cli() {
  if (const char* env = std::getenv("NAV4D_CLI"); env != nullptr && *env != '\0') return env;
  return NAV4D_CLI_PATH;
}

/// One fresh process: the command's wall time in ms, or nullopt when it failed (its output is
/// left on stderr).
inline std::optional<double> run_process(const std::string& command) {
  const auto t0 = std::chrono::steady_clock::now();
  const int rc = std::system((command + " > /dev/null").c_str());
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  if (rc != 0) {
    std::fprintf(stderr, "failed (%d): %s\n", rc, command.c_str());
    return std::nullopt;
  }
  return ms;
}

/// A number of a JSON file written by the command (a top-level key), or nullopt.
inline std::optional<double> json_number(const std::filesystem::path& file, const std::string& key) {
  std::ifstream in(file);
  const auto j = nlohmann::json::parse(in, nullptr, false);
  if (j.is_discarded() || !j.contains(key) || !j[key].is_number()) return std::nullopt;
  return j[key].get<double>();
}

/// A path quoted for the shell.
inline std::string quoted(const std::filesystem::path& p) {
  std::string out = "'";
  for (const char c : p.string()) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

}  // namespace nav4d::bench
