/// @file
/// @brief Schlingel coordinates chi = (zeta, x, y, z), the metric eta and the interval ds^2.
///
/// Index order everywhere in nav4d is (zeta, x, y, z): index 0 is zeta = c * t.
#pragma once

#include <Eigen/Core>

namespace nav4d::spacetime {

/// The paper's speed of light by "unit reduction": c = 1 m/s (docs/equations.md#c).
inline constexpr double kPaperSpeedOfLight = 1.0;
/// The SI speed of light, m/s.
inline constexpr double kSpeedOfLightSI = 299'792'458.0;

/// Component indices of a four-vector.
inline constexpr int kZeta = 0;
inline constexpr int kX = 1;
inline constexpr int kY = 2;
inline constexpr int kZ = 3;

/// A four-vector chi^mu = [zeta, x, y, z] in metres, Eq. (2) [eq:ViererVektor].
using FourVector = Eigen::Vector4d;

/// Minkowski metric eta = diag(+1, -1, -1, -1), signature (+---) of Eq. (1).
[[nodiscard]] Eigen::Matrix4d minkowski_metric();

/// Interval ds^2 = dzeta^2 - dx^2 - dy^2 - dz^2 of a displacement, Eq. (1)
/// [eq:EinsteinSummenkonvention]. Throws InvalidArgument on non-finite input.
[[nodiscard]] double interval(const FourVector& d);

/// Minkowski inner product a^T eta b.
[[nodiscard]] double minkowski_dot(const FourVector& a, const FourVector& b);

/// The four-vector of an event at time t_s (seconds) and position p (metres): [c t, x, y, z],
/// Eq. (2) with zeta = c t (Eq. (1)). c must be finite and > 0.
[[nodiscard]] FourVector four_vector(double t_s, const Eigen::Vector3d& p, double c);

/// Causal character of a displacement under (+---).
enum class IntervalKind { kTimelike, kLightlike, kSpacelike };
/// Classifies ds^2 with a relative tolerance `rel_tol` on |ds^2| / (dzeta^2 + |dx|^2).
[[nodiscard]] IntervalKind classify(const FourVector& d, double rel_tol = 1e-12);

/// Throws InvalidArgument unless c is finite and > 0; message names c.
void require_valid_c(double c);

}  // namespace nav4d::spacetime
