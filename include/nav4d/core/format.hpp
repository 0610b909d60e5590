/// @file
/// @brief Small number formatting helpers for error messages (libstdc++ 12 has no std::format).
#pragma once

#include <string>

namespace nav4d {

/// Shortest round-trip decimal text of a double ("nan", "inf", "-inf" included).
[[nodiscard]] std::string fmt_num(double value);

/// A computed quantity for a message: `decimals` digits after the point, trailing zeros dropped
/// ("0.205" for 0.2048000000000001 at 3, "130" for 130.0).
[[nodiscard]] std::string fmt_num(double value, int decimals);

}  // namespace nav4d
