/// @file
/// @brief Argument checks.
#include "nav4d/core/check.hpp"

#include <cmath>
#include <string>

#include "nav4d/core/error.hpp"
#include "nav4d/core/format.hpp"

namespace nav4d {

void require_finite(std::string_view name, double value) {
  if (!std::isfinite(value)) {
    throw InvalidArgument(std::string(name) + " = " + fmt_num(value) + " must be finite");
  }
}

void require_finite(std::string_view name, const Eigen::Ref<const Eigen::MatrixXd>& value) {
  for (Eigen::Index i = 0; i < value.size(); ++i) {
    const double v = value(i % value.rows(), i / value.rows());
    if (!std::isfinite(v)) {
      throw InvalidArgument(std::string(name) + " component " + std::to_string(i) + " = " +
                            fmt_num(v) + " must be finite");
    }
  }
}

void require_positive(std::string_view name, double value) {
  if (!std::isfinite(value) || !(value > 0.0)) {
    throw InvalidArgument(std::string(name) + " = " + fmt_num(value) +
                          " must be finite and > 0");
  }
}

void require_non_negative(std::string_view name, double value) {
  if (!std::isfinite(value) || value < 0.0) {
    throw InvalidArgument(std::string(name) + " = " + fmt_num(value) +
                          " must be finite and >= 0");
  }
}

void require_in_range(std::string_view name, double value, double lo, double hi) {
  if (!(value >= lo && value <= hi)) {
    throw InvalidArgument(std::string(name) + " = " + fmt_num(value) + " must be in [" +
                          fmt_num(lo) + ", " + fmt_num(hi) + "]");
  }
}

}  // namespace nav4d
