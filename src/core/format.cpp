/// @file
/// @brief Number formatting for messages.
#include "nav4d/core/format.hpp"

#include <algorithm>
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
  // Trailing zeros (and a bare point) off, then "-0" as "0": a range of the buffer, no string
  // edits (GCC 12's -Wrestrict misfires on short assignments under the sanitizers).
  const char* begin = buf.data();
  const char* end = res.ptr;
  if (std::find(begin, end, '.') != end) {
    while (end[-1] == '0') --end;
    if (end[-1] == '.') --end;
  }
  if (end - begin == 2 && begin[0] == '-' && begin[1] == '0') ++begin;
  return {begin, end};
}

}  // namespace nav4d
