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

std::string fmt_num(double value, int decimals) {
  if (!std::isfinite(value)) return fmt_num(value);
  std::array<char, 400> buf{};  // DBL_MAX in fixed notation has 309 digits
  const auto res = std::to_chars(buf.data(), buf.data() + buf.size(), value, std::chars_format::fixed, decimals);
  std::string out(buf.data(), res.ptr);
  if (out.find('.') != std::string::npos) {
    while (out.back() == '0') out.pop_back();
    if (out.back() == '.') out.pop_back();
  }
  if (out == "-0") out = "0";
  return out;
}

}  // namespace nav4d
