/// @file
/// @brief Number formatting for messages.
#include "nav4d/core/format.hpp"

#include <array>
#include <charconv>
#include <cmath>

namespace nav4d {

std::string fmt_num(double value) {
  if (std::isnan(value)) return "nan";
  if (std::isinf(value)) return value > 0 ? "inf" : "-inf";
  std::array<char, 64> buf{};
  // Shortest text that reads back to the same double.
  const auto res = std::to_chars(buf.data(), buf.data() + buf.size(), value);
  return {buf.data(), res.ptr};
}

}  // namespace nav4d
