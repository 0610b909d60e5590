/// @file
/// @brief SO(3) helpers shared by every module that rotates: the skew matrix, the exponential of a
/// rotation vector and its logarithm (inline: they sit in the IMU's per-sample loop).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>

namespace nav4d::spacetime {

/// Skew-symmetric matrix [v]x: skew(a) b = a x b.
[[nodiscard]] inline Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d m;
  m << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return m;
}

/// SO(3) exponential of a rotation vector.
[[nodiscard]] inline Eigen::Quaterniond exp_so3(const Eigen::Vector3d& w) {
  const double theta2 = w.squaredNorm();
  // One IMU step turns by far less than 0.05 rad: there the Taylor series of cos(theta/2) and
  // sin(theta/2)/theta, cut after the h^6 terms (h = theta/2), are exact to double precision
  // (first dropped term h^8/9! < 1e-18) and cost no sin/cos.
  if (theta2 < 0.05 * 0.05) {
    const double h2 = 0.25 * theta2;
    const double c = 1.0 - h2 / 2.0 * (1.0 - h2 / 12.0 * (1.0 - h2 / 30.0 * (1.0 - h2 / 56.0)));
    const double s = 0.5 * (1.0 - h2 / 6.0 * (1.0 - h2 / 20.0 * (1.0 - h2 / 42.0)));
    return {c, s * w.x(), s * w.y(), s * w.z()};  // unit to rounding: c^2 + s^2 theta^2 = 1
  }
  const double theta = std::sqrt(theta2);
  const double half = 0.5 * theta;
  const Eigen::Vector3d axis = w / theta;
  return {std::cos(half), std::sin(half) * axis.x(), std::sin(half) * axis.y(), std::sin(half) * axis.z()};
}

/// SO(3) logarithm (rotation vector, |result| <= pi).
[[nodiscard]] inline Eigen::Vector3d log_so3(const Eigen::Quaterniond& q_in) {
  Eigen::Quaterniond q = q_in.normalized();
  if (q.w() < 0) q.coeffs() = -q.coeffs();
  const Eigen::Vector3d v = q.vec();
  const double s = v.norm();
  if (s < 1e-12) return 2.0 * v;
  return 2.0 * std::atan2(s, q.w()) * v / s;
}

}  // namespace nav4d::spacetime
