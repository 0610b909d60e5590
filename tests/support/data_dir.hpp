/// @file
/// @brief Where tests find ../shared/data: NAV4D_DATA_DIR in the environment, else the build-time
/// default. Tests that need a dataset call GTEST_SKIP with the path they looked for.
#pragma once

#include <cstdlib>
#include <filesystem>
#include <string>

namespace nav4d::test {

inline std::filesystem::path data_dir() {
  if (const char* env = std::getenv("NAV4D_DATA_DIR"); env != nullptr && *env != '\0') return env;
  return NAV4D_DATA_DIR_DEFAULT;
}

/// Path of a dataset file or folder below data_dir().
inline std::filesystem::path dataset(const std::string& rel) { return data_dir() / rel; }

}  // namespace nav4d::test

#define NAV4D_REQUIRE_DATASET(path)                                                 \
  do {                                                                              \
    if (!std::filesystem::exists(path))                                             \
      GTEST_SKIP() << "dataset not found at " << (path).string()                    \
                   << " (set NAV4D_DATA_DIR to the folder of the public datasets)"; \
  } while (false)
