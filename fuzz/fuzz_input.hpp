/// @file
/// @brief What every fuzz harness shares: the input bytes as a file of a given name (the readers
/// take paths), and the rule that a reader may refuse input only with a nav4d::Error.
#pragma once

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

namespace nav4d::fuzz {

/// A folder of this process under the temporary directory (created once).
inline const std::filesystem::path& work_dir() {
  static const std::filesystem::path dir = [] {
    const auto d = std::filesystem::temp_directory_path() / ("nav4d_fuzz_" + std::to_string(::getpid()));
    std::filesystem::create_directories(d);
    return d;
  }();
  return dir;
}

/// Writes the input to work_dir()/name (parents created) and returns the path.
inline std::filesystem::path as_file(const std::uint8_t* data, std::size_t size, const std::string& name) {
  const auto p = work_dir() / name;
  std::filesystem::create_directories(p.parent_path());
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  return p;
}

}  // namespace nav4d::fuzz

/// The harness body: `call` reads the input; a nav4d::Error (a clear refusal) is fine, anything
/// else (another exception, a crash, a sanitizer report, a hang) is a finding.
#define NAV4D_FUZZ_TARGET(call)                                                       \
  extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) { \
    try {                                                                             \
      call;                                                                           \
    } catch (const nav4d::Error&) {                                                   \
    }                                                                                 \
    return 0;                                                                         \
  }
