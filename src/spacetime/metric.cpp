/// @file
/// @brief Metric and interval, Eqs. (1)-(2).
#include "nav4d/spacetime/metric.hpp"

#include <cmath>

#include "nav4d/core/check.hpp"
#include "nav4d/core/error.hpp"
#include "nav4d/core/format.hpp"

namespace nav4d::spacetime {

void require_valid_c(double c) {
  if (!std::isfinite(c) || !(c > 0.0)) {
    throw InvalidArgument("speed of light c = " + fmt_num(c) + " m/s must be finite and > 0");
  }
}

Eigen::Matrix4d minkowski_metric() { return Eigen::Vector4d(1, -1, -1, -1).asDiagonal(); }

double minkowski_dot(const FourVector& a, const FourVector& b) {
  require_finite("four-vector a", a);
  require_finite("four-vector b", b);
  return a(kZeta) * b(kZeta) - a(kX) * b(kX) - a(kY) * b(kY) - a(kZ) * b(kZ);
}

double interval(const FourVector& d) { return minkowski_dot(d, d); }

FourVector four_vector(double t_s, const Eigen::Vector3d& p, double c) {
  require_valid_c(c);
  require_finite("time t", t_s);
  require_finite("position p", p);
  return {c * t_s, p.x(), p.y(), p.z()};
}

IntervalKind classify(const FourVector& d, double rel_tol) {
  const double s2 = interval(d);
  const double scale = d(kZeta) * d(kZeta) + d.tail<3>().squaredNorm();
  if (std::abs(s2) <= rel_tol * scale) return IntervalKind::kLightlike;
  return s2 > 0 ? IntervalKind::kTimelike : IntervalKind::kSpacelike;
}

}  // namespace nav4d::spacetime
