/// @file
/// @brief Lorentz factor Gamma (Eq. 4) and the general boost Lambda(v) (Eq. 9).
///
/// Domain: |v| < c, every component finite, c finite and > 0. Outside it every function throws
/// nav4d::SuperluminalError (|v| >= c) or nav4d::InvalidArgument (NaN, inf, c <= 0); no function
/// here ever returns NaN.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <limits>

namespace nav4d::spacetime {

namespace detail {
/// Throws the error of beta() for arguments outside its domain.
[[noreturn]] void throw_beta_domain(double speed, double c);
}  // namespace detail

/// beta = |v| / c. Throws unless 0 <= speed < c (c finite and > 0, speed finite).
[[nodiscard]] inline double beta(double speed, double c) {
  // One comparison chain; NaN fails every comparison, so it takes the throwing branch too.
  if (!(c > 0.0 && c <= std::numeric_limits<double>::max() && speed >= 0.0 && speed < c)) [[unlikely]] {
    detail::throw_beta_domain(speed, c);
  }
  return speed / c;
}

/// Lorentz factor Gamma = 1 / sqrt(1 - (v/c)^2), Eq. (4) [eq:LorentzFaktor], evaluated as
/// 1 / sqrt((1 - beta)(1 + beta)), which keeps full relative precision as beta -> 1.
[[nodiscard]] inline double lorentz_factor(double speed, double c) {
  const double b = beta(speed, c);
  return 1.0 / std::sqrt((1.0 - b) * (1.0 + b));
}
/// Gamma of a velocity vector (m/s).
[[nodiscard]] double lorentz_factor(const Eigen::Vector3d& v, double c);

/// Gamma - 1 without cancellation: beta^2 Gamma^2 / (Gamma + 1). Exact identity; at small speed
/// it is ~ beta^2 / 2 where 1/sqrt(1-beta^2) - 1 would round to 0.
[[nodiscard]] inline double lorentz_factor_minus_one(double speed, double c) {
  const double g = lorentz_factor(speed, c);  // checks the domain
  const double b = speed / c;
  return b * b * g * g / (g + 1.0);
}

/// Rapidity w = atanh(beta), so Gamma = cosh(w) and beta = tanh(w).
[[nodiscard]] double rapidity(double speed, double c);
/// Gamma = cosh(w) from a rapidity; throws on non-finite w.
[[nodiscard]] double lorentz_factor_from_rapidity(double w);

/// The general boost matrix Lambda(v) exactly as printed in Eq. (9) [eq:LorentzBoost], index order
/// (zeta, x, y, z). The coefficient (Gamma - 1) / v^2 is evaluated as Gamma^2 / (c^2 (Gamma + 1)),
/// the same number without the 0/0 at v = 0, so Lambda(0) = I exactly.
[[nodiscard]] Eigen::Matrix4d boost(const Eigen::Vector3d& v, double c);

/// Velocity of an object moving at u (frame S) as seen from a frame S' moving at v relative to S
/// (relativistic velocity subtraction, from Lambda(v) applied to the four-velocity of u).
[[nodiscard]] Eigen::Vector3d relative_velocity(const Eigen::Vector3d& u, const Eigen::Vector3d& v, double c);

}  // namespace nav4d::spacetime
