/// @file
/// @brief The messages of the argument checks.
#include "nav4d/core/check.hpp"

#include <string>

#include "nav4d/core/error.hpp"
#include "nav4d/core/format.hpp"

namespace nav4d::detail {

void throw_not_finite(std::string_view name, double value) {
  throw InvalidArgument(std::string(name) + " = " + fmt_num(value) + " must be finite");
}

void throw_component_not_finite(std::string_view name, Eigen::Index i, double value) {
  throw InvalidArgument(std::string(name) + " component " + std::to_string(i) + " = " + fmt_num(value) +
                        " must be finite");
}

void throw_not_positive(std::string_view name, double value) {
  throw InvalidArgument(std::string(name) + " = " + fmt_num(value) + " must be finite and > 0");
}

void throw_negative(std::string_view name, double value) {
  throw InvalidArgument(std::string(name) + " = " + fmt_num(value) + " must be finite and >= 0");
}

void throw_out_of_range(std::string_view name, double value, double lo, double hi) {
  throw InvalidArgument(std::string(name) + " = " + fmt_num(value) + " must be in [" + fmt_num(lo) + ", " +
                        fmt_num(hi) + "]");
}

}  // namespace nav4d::detail
