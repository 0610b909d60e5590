/// @file
/// @brief Order statistics shared by every module: one definition of each median.
#pragma once

#include <algorithm>
#include <cstddef>
#include <iterator>
#include <optional>
#include <vector>

namespace nav4d {

/// The median of a sample: the middle value, and for an even count the mean of the two middle
/// values (as numpy and evo define it). Linear time. Empty: nullopt (the caller says what an empty
/// set means: 0, NaN or an absent field).
template <class T>
[[nodiscard]] std::optional<double> median(std::vector<T> v) {
  if (v.empty()) return std::nullopt;
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  if (v.size() % 2 == 1) return static_cast<double>(*mid);
  return 0.5 * (static_cast<double>(*std::max_element(v.begin(), mid)) + static_cast<double>(*mid));
}

/// The upper median: the element of rank floor(n / 2), always a member of the sample (for an even
/// count the larger of the two middle values). Linear time. Used where a value must be one of
/// the samples (a pixel's depth, a region's centroid coordinate) and for the per-frame figures
/// of the perception and VIO summaries. Empty: nullopt. Reorders `v`.
template <class T>
[[nodiscard]] std::optional<double> upper_median_inplace(std::vector<T>& v) {
  if (v.empty()) return std::nullopt;
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return static_cast<double>(*mid);
}

/// The upper median of a copy (see upper_median_inplace).
template <class T>
[[nodiscard]] std::optional<double> upper_median(std::vector<T> v) {
  return upper_median_inplace(v);
}

}  // namespace nav4d
