/// @file
/// @brief Library version.
#pragma once

namespace nav4d {
/// Semantic version of the nav4d library and tool.
[[nodiscard]] const char* version() noexcept;
}  // namespace nav4d
