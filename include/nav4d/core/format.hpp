/// @file
/// @brief Small number formatting helpers for error messages (libstdc++ 12 has no std::format).
#pragma once

#include <string>

namespace nav4d {

/// Shortest round-trip decimal text of a double ("nan", "inf", "-inf" included).
[[nodiscard]] std::string fmt_num(double value);

}  // namespace nav4d
