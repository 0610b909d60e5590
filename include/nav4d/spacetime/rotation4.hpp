/// @file
/// @brief The six plane rotations of the paper's rotation table, in index order (zeta, x, y, z).
///
/// The paper prints the matrices with index order (x, y, z, zeta). nav4d keeps one order,
/// (zeta, x, y, z), and keeps each printed matrix's map on the named coordinates, signs included
/// (docs/equations.md#rotation-table). All six are Euclidean rotations (orthogonal, det 1), as
/// printed; the hyperbolic zeta mixing of relative motion is the boost (lorentz.hpp).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace nav4d::spacetime {

/// R_xy(psi): x' = cos psi x - sin psi y, y' = sin psi x + cos psi y (yaw about z).
[[nodiscard]] Eigen::Matrix4d rot_xy(double psi);
/// R_xz(theta): x' = cos theta x + sin theta z, z' = -sin theta x + cos theta z (pitch about y).
[[nodiscard]] Eigen::Matrix4d rot_xz(double theta);
/// R_yz(phi): y' = cos phi y - sin phi z, z' = sin phi y + cos phi z (roll about x).
[[nodiscard]] Eigen::Matrix4d rot_yz(double phi);
/// R_zeta,z(psi'): z' = cos psi' z + sin psi' zeta, zeta' = -sin psi' z + cos psi' zeta.
[[nodiscard]] Eigen::Matrix4d rot_zeta_z(double psi_p);
/// R_zeta,y(theta'): y' = cos theta' y + sin theta' zeta, zeta' = -sin theta' y + cos theta' zeta.
[[nodiscard]] Eigen::Matrix4d rot_zeta_y(double theta_p);
/// R_zeta,x(phi'): x' = cos phi' x - sin phi' zeta, zeta' = sin phi' x + cos phi' zeta.
[[nodiscard]] Eigen::Matrix4d rot_zeta_x(double phi_p);

/// The six angles of a space-time orientation, radians: spatial yaw psi, pitch theta, roll phi
/// and the temporal-shifted psi', theta', phi' (Eq. 11).
struct Angles6 {
  double psi = 0.0;
  double theta = 0.0;
  double phi = 0.0;
  double psi_p = 0.0;
  double theta_p = 0.0;
  double phi_p = 0.0;
};

/// The spatial rotation R_xy(psi) R_xz(theta) R_yz(phi) as a 3x3 matrix on (x, y, z): the usual
/// z-y-x (yaw-pitch-roll) rotation Rz(psi) Ry(theta) Rx(phi).
[[nodiscard]] Eigen::Matrix3d spatial_rotation(double psi, double theta, double phi);

/// Yaw, pitch, roll (psi, theta, phi) of a rotation matrix, the inverse of spatial_rotation with
/// theta in [-pi/2, pi/2]. Throws InvalidArgument if r is not a rotation (tolerance 1e-6).
[[nodiscard]] Eigen::Vector3d yaw_pitch_roll(const Eigen::Matrix3d& r);

/// Yaw, pitch, roll of the rotation of a quaternion (normalised first; the same angles as
/// yaw_pitch_roll(q.toRotationMatrix()) without forming the matrix). Throws InvalidArgument for a
/// zero or non-finite quaternion.
[[nodiscard]] Eigen::Vector3d yaw_pitch_roll(const Eigen::Quaterniond& q);

/// R_6, the composition of the six rotations in the order nav4d defines
/// (docs/equations.md#eq-3): R_6 = R_zeta,z(psi') R_zeta,y(theta') R_zeta,x(phi')
///                                · R_xy(psi) R_xz(theta) R_yz(phi).
/// The spatial three act first, then the three zeta-plane rotations.
[[nodiscard]] Eigen::Matrix4d rotation6(const Angles6& a);

/// Splits a 4x4 rotation into the six angles of rotation6 (principal ranges: psi', psi in
/// (-pi, pi], theta', phi', theta in [-pi/2, pi/2]). Throws InvalidArgument unless r is orthogonal
/// with det 1 (tolerance 1e-6).
[[nodiscard]] Angles6 angles6(const Eigen::Matrix4d& r);

}  // namespace nav4d::spacetime
