/// @file
/// @brief Argument checks that throw nav4d::InvalidArgument naming parameter, value and range.
#pragma once

#include <Eigen/Core>
#include <string_view>

namespace nav4d {

/// Throws InvalidArgument unless value is finite.
void require_finite(std::string_view name, double value);
/// Throws InvalidArgument unless every component is finite.
void require_finite(std::string_view name, const Eigen::Ref<const Eigen::MatrixXd>& value);
/// Throws InvalidArgument unless value is finite and > 0.
void require_positive(std::string_view name, double value);
/// Throws InvalidArgument unless value is finite and >= 0.
void require_non_negative(std::string_view name, double value);
/// Throws InvalidArgument unless lo <= value <= hi.
void require_in_range(std::string_view name, double value, double lo, double hi);

}  // namespace nav4d
