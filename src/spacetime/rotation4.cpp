/// @file
/// @brief The rotation table and R_6.
#include "nav4d/spacetime/rotation4.hpp"

#include <Eigen/Dense>
#include <cmath>

#include "nav4d/core/check.hpp"
#include "nav4d/core/error.hpp"
#include "nav4d/core/format.hpp"
#include "nav4d/spacetime/metric.hpp"

namespace nav4d::spacetime {
namespace {

/// Rotation in the plane (i, j): e'_i = c e_i + s_ij e_j ... built from the printed map
/// i' = cos a * i + sign * sin a * j, j' = -sign * sin a * i + cos a * j.
Eigen::Matrix4d plane(int i, int j, double a, double sign, const char* name) {
  require_finite(name, a);
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  const double c = std::cos(a);
  const double s = std::sin(a);
  m(i, i) = c;
  m(i, j) = sign * s;
  m(j, i) = -sign * s;
  m(j, j) = c;
  return m;
}

template <int N>
void require_rotation(const Eigen::Matrix<double, N, N>& r, const char* what) {
  if (!r.allFinite()) throw InvalidArgument(std::string(what) + " has a non-finite entry");
  const double ortho = (r.transpose() * r - Eigen::Matrix<double, N, N>::Identity()).norm();
  const double det = r.determinant();
  if (ortho > 1e-6 || std::abs(det - 1.0) > 1e-6) {
    throw InvalidArgument(std::string(what) + " must be a rotation (R^T R = I, det 1); got |R^T R - I| = " +
                          fmt_num(ortho) + ", det = " + fmt_num(det));
  }
}

}  // namespace

// Printed (x,y,z,zeta) maps, re-indexed to (zeta,x,y,z); see the header for each map.
Eigen::Matrix4d rot_xy(double psi) { return plane(kX, kY, psi, -1.0, "angle psi"); }
Eigen::Matrix4d rot_xz(double theta) { return plane(kX, kZ, theta, +1.0, "angle theta"); }
Eigen::Matrix4d rot_yz(double phi) { return plane(kY, kZ, phi, -1.0, "angle phi"); }
Eigen::Matrix4d rot_zeta_z(double psi_p) { return plane(kZ, kZeta, psi_p, +1.0, "angle psi'"); }
Eigen::Matrix4d rot_zeta_y(double theta_p) { return plane(kY, kZeta, theta_p, +1.0, "angle theta'"); }
Eigen::Matrix4d rot_zeta_x(double phi_p) { return plane(kX, kZeta, phi_p, -1.0, "angle phi'"); }

Eigen::Matrix3d spatial_rotation(double psi, double theta, double phi) {
  return (rot_xy(psi) * rot_xz(theta) * rot_yz(phi)).bottomRightCorner<3, 3>();
}

Eigen::Vector3d yaw_pitch_roll(const Eigen::Matrix3d& r) {
  require_rotation(r, "rotation matrix");
  const double theta = std::asin(std::clamp(-r(2, 0), -1.0, 1.0));
  const double psi = std::atan2(r(1, 0), r(0, 0));
  const double phi = std::atan2(r(2, 1), r(2, 2));
  return {psi, theta, phi};
}

Eigen::Vector3d yaw_pitch_roll(const Eigen::Quaterniond& q_in) {
  const double n2 = q_in.squaredNorm();
  if (!(n2 > 0.0) || !std::isfinite(n2)) {
    throw InvalidArgument("quaternion of norm " + fmt_num(std::sqrt(n2)) + " has no rotation");
  }
  // A unit quaternion (to rounding) is used as it is.
  const Eigen::Quaterniond q(std::abs(n2 - 1.0) < 1e-14 ? q_in.coeffs()
                                                        : Eigen::Vector4d(q_in.coeffs() / std::sqrt(n2)));
  const double w = q.w(), x = q.x(), y = q.y(), z = q.z();
  // The entries r(1,0), r(0,0), r(2,0), r(2,1), r(2,2) of the rotation matrix of q.
  const double theta = std::asin(std::clamp(2.0 * (w * y - x * z), -1.0, 1.0));
  const double psi = std::atan2(2.0 * (x * y + w * z), 1.0 - 2.0 * (y * y + z * z));
  const double phi = std::atan2(2.0 * (y * z + w * x), 1.0 - 2.0 * (x * x + y * y));
  return {psi, theta, phi};
}

Eigen::Matrix4d rotation6(const Angles6& a) {
  return rot_zeta_z(a.psi_p) * rot_zeta_y(a.theta_p) * rot_zeta_x(a.phi_p) * rot_xy(a.psi) * rot_xz(a.theta) *
         rot_yz(a.phi);
}

Angles6 angles6(const Eigen::Matrix4d& r) {
  require_rotation(r, "4D rotation matrix");
  // The spatial part fixes e_zeta, so R_6 e_zeta = R_t e_zeta
  //   = (cos psi' cos theta' cos phi', -sin phi', sin theta' cos phi', sin psi' cos theta' cos phi').
  const Eigen::Vector4d u = r.col(kZeta);
  Angles6 a;
  a.phi_p = std::asin(std::clamp(-u(kX), -1.0, 1.0));
  a.theta_p = std::atan2(u(kY), std::hypot(u(kZeta), u(kZ)));
  a.psi_p = std::atan2(u(kZ), u(kZeta));
  const Eigen::Matrix4d rt = rot_zeta_z(a.psi_p) * rot_zeta_y(a.theta_p) * rot_zeta_x(a.phi_p);
  const Eigen::Matrix4d rs = rt.transpose() * r;
  const Eigen::Vector3d ypr = yaw_pitch_roll(rs.bottomRightCorner<3, 3>());
  a.psi = ypr(0);
  a.theta = ypr(1);
  a.phi = ypr(2);
  return a;
}

}  // namespace nav4d::spacetime
