/// @file
/// @brief Library version (from CMake's project version).
#include "nav4d/core/version.hpp"

namespace nav4d {
const char* version() noexcept { return NAV4D_VERSION_STRING; }
}  // namespace nav4d
