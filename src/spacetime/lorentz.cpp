/// @file
/// @brief Lorentz factor and boost, Eqs. (4) and (9).
#include "nav4d/spacetime/lorentz.hpp"

#include <cmath>

#include "nav4d/core/check.hpp"
#include "nav4d/core/error.hpp"
#include "nav4d/core/format.hpp"
#include "nav4d/spacetime/metric.hpp"

namespace nav4d::spacetime {

namespace detail {
void throw_beta_domain(double speed, double c) {
  require_valid_c(c);
  if (!std::isfinite(speed) || speed < 0.0) {
    throw InvalidArgument("speed |v| = " + fmt_num(speed) + " m/s must be finite and >= 0");
  }
  throw SuperluminalError("speed |v| = " + fmt_num(speed) + " m/s must be < c = " + fmt_num(c) +
                              " m/s (the Lorentz factor is undefined at v >= c)",
                          speed, c);
}
}  // namespace detail

double lorentz_factor(const Eigen::Vector3d& v, double c) {
  require_finite("velocity v", v);
  return lorentz_factor(v.norm(), c);
}

double rapidity(double speed, double c) { return std::atanh(beta(speed, c)); }

double lorentz_factor_from_rapidity(double w) {
  require_finite("rapidity w", w);
  return std::cosh(w);
}

Eigen::Matrix4d boost(const Eigen::Vector3d& v, double c) {
  require_finite("boost velocity v", v);
  const double g = lorentz_factor(v.norm(), c);
  // (Gamma - 1) / v^2 == Gamma^2 / (c^2 (Gamma + 1)): no 0/0 at v = 0.
  const double k = g * g / (c * c * (g + 1.0));
  Eigen::Matrix4d m;
  m(0, 0) = g;
  for (int i = 0; i < 3; ++i) {
    m(0, i + 1) = -g * v(i) / c;
    m(i + 1, 0) = -g * v(i) / c;
    for (int j = 0; j < 3; ++j) m(i + 1, j + 1) = (i == j ? 1.0 : 0.0) + k * (v(i) * v(j));
  }
  return m;
}

Eigen::Vector3d relative_velocity(const Eigen::Vector3d& u, const Eigen::Vector3d& v, double c) {
  const double gu = lorentz_factor(u, c);
  const Eigen::Vector4d four_velocity(gu * c, gu * u.x(), gu * u.y(), gu * u.z());
  const Eigen::Vector4d seen = boost(v, c) * four_velocity;
  return seen.tail<3>() * (c / seen(0));
}

}  // namespace nav4d::spacetime
