/// @file
/// @brief Eqs. (7), (8), (11).
#include "nav4d/spacetime/translation4.hpp"

#include "nav4d/core/check.hpp"
#include "nav4d/spacetime/lorentz.hpp"

namespace nav4d::spacetime {

Matrix5d homogeneous_translation4(const FourVector& t) {
  require_finite("4D translation T", t);
  Matrix5d m = Matrix5d::Zero();
  m.topLeftCorner<4, 4>() = minkowski_metric();  // diag(1,-1,-1,-1) as printed
  m.block<4, 1>(0, 4) = t;
  m(4, 4) = 1.0;
  return m;
}

Matrix5d pure_translation4(const FourVector& t) {
  require_finite("4D translation T", t);
  Matrix5d m = Matrix5d::Identity();
  m.block<4, 1>(0, 4) = t;
  return m;
}

FourVector apply_homogeneous(const Matrix5d& m, const FourVector& p) {
  require_finite("four-vector point", p);
  Vector5d h;
  h << p, 1.0;
  const Vector5d out = m * h;
  return out.head<4>();
}

double tau_gamma(const Eigen::Vector3d& v, double c, TauReading reading) {
  require_finite("velocity v", v);
  return reading == TauReading::kGamma ? lorentz_factor(v.norm(), c) : lorentz_factor_minus_one(v.norm(), c);
}

}  // namespace nav4d::spacetime
