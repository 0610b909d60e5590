/// @file
/// @brief The 5x5 homogeneous 4D translation of Eq. (7), literally, and the temporal translation
/// T_zeta of Eq. (8).
#pragma once

#include <Eigen/Core>

#include "nav4d/core/check.hpp"
#include "nav4d/core/enum_names.hpp"
#include "nav4d/spacetime/metric.hpp"

namespace nav4d::spacetime {

using Matrix5d = Eigen::Matrix<double, 5, 5>;
using Vector5d = Eigen::Matrix<double, 5, 1>;

/// Eq. (7) [eq:HomogeneMatrix4DTranslation] exactly as printed: linear block diag(1,-1,-1,-1)
/// and translation column (T_zeta, T_x, T_y, T_z). Acting on a homogeneous point (zeta,x,y,z,1)
/// it gives (zeta + T_zeta, T_x - x, T_y - y, T_z - z, 1): the spatial parity eta followed by the
/// translation (docs/equations.md#eq-7). It equals pure_translation4(T) * diag(eta, 1).
[[nodiscard]] Matrix5d homogeneous_translation4(const FourVector& t);

/// The pure 4D translation [I4 T; 0 1], the reading nav4d's pose uses (docs/equations.md#eq-7).
[[nodiscard]] Matrix5d pure_translation4(const FourVector& t);

/// Applies a 5x5 homogeneous matrix to a four-vector point (appends 1, drops it after).
[[nodiscard]] FourVector apply_homogeneous(const Matrix5d& m, const FourVector& p);

/// Which number stands for the paper's tau_Gamma (docs/equations.md#tau).
enum class TauReading {
  kGamma,          ///< tau_Gamma = Gamma = Lambda^0_0 (default; the boost's time-time component)
  kGammaMinusOne,  ///< tau_Gamma = Gamma - 1 (vanishes at rest)
};
inline constexpr EnumNames<TauReading, 2> kTauReadingNames{
    {{TauReading::kGamma, "gamma"}, {TauReading::kGammaMinusOne, "gamma-1"}}};

/// tau_Gamma of a velocity (m/s) under a reading. Throws as lorentz_factor does.
[[nodiscard]] double tau_gamma(const Eigen::Vector3d& v, double c, TauReading reading);

/// Temporal translation T_zeta = tau_Gamma * |(T_x, T_y, T_z)|, Eq. (8)
/// [eq:Transformationskonstante]. tau must be finite and >= 0; t must be finite.
[[nodiscard]] inline double temporal_translation(double tau, const Eigen::Vector3d& t) {
  require_non_negative("tau_Gamma", tau);
  require_finite("3D translation", t);
  return tau * t.norm();
}

/// Temporal-shifted angles [psi', theta', phi'] = [psi, theta, phi] (1 + tau_Gamma), Eq. (11)
/// [eq:WinkelTransformation]. Returns (psi', theta', phi').
[[nodiscard]] inline Eigen::Vector3d temporal_shifted_angles(const Eigen::Vector3d& psi_theta_phi, double tau) {
  require_non_negative("tau_Gamma", tau);
  require_finite("angles [psi, theta, phi]", psi_theta_phi);
  return psi_theta_phi * (1.0 + tau);
}

}  // namespace nav4d::spacetime
