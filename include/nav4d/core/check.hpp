/// @file
/// @brief Argument checks that throw nav4d::InvalidArgument naming parameter, value and range.
///
/// The tests are inline (they run per sample in the positioning pipeline); building and throwing
/// the message is out of line.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <string_view>

namespace nav4d {
namespace detail {
[[noreturn]] void throw_not_finite(std::string_view name, double value);
[[noreturn]] void throw_component_not_finite(std::string_view name, Eigen::Index i, double value);
[[noreturn]] void throw_not_positive(std::string_view name, double value);
[[noreturn]] void throw_negative(std::string_view name, double value);
[[noreturn]] void throw_out_of_range(std::string_view name, double value, double lo, double hi);
}  // namespace detail

/// Throws InvalidArgument unless value is finite.
inline void require_finite(std::string_view name, double value) {
  if (!std::isfinite(value)) [[unlikely]]
    detail::throw_not_finite(name, value);
}
/// Throws InvalidArgument unless every component is finite (names the first that is not).
template <class Derived>
void require_finite(std::string_view name, const Eigen::DenseBase<Derived>& value) {
  if (value.allFinite()) [[likely]]
    return;
  for (Eigen::Index i = 0; i < value.size(); ++i) {
    const double v = value(i % value.rows(), i / value.rows());
    if (!std::isfinite(v)) detail::throw_component_not_finite(name, i, v);
  }
}
/// Throws InvalidArgument unless value is finite and > 0.
inline void require_positive(std::string_view name, double value) {
  if (!std::isfinite(value) || !(value > 0.0)) [[unlikely]]
    detail::throw_not_positive(name, value);
}
/// Throws InvalidArgument unless value is finite and >= 0.
inline void require_non_negative(std::string_view name, double value) {
  if (!std::isfinite(value) || value < 0.0) [[unlikely]]
    detail::throw_negative(name, value);
}
/// Throws InvalidArgument unless lo <= value <= hi.
inline void require_in_range(std::string_view name, double value, double lo, double hi) {
  if (!(value >= lo && value <= hi)) [[unlikely]]
    detail::throw_out_of_range(name, value, lo, hi);
}

}  // namespace nav4d
