/// @file
/// @brief The 10-DoF space-time pose chi = (R_6 | T_4) of Eq. (3) [eq:Spatio-Temoral-Motion].
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "nav4d/spacetime/metric.hpp"
#include "nav4d/spacetime/rotation4.hpp"
#include "nav4d/spacetime/translation4.hpp"

namespace nav4d::spacetime {

/// A space-time pose: 4 translations (T_zeta, T_x, T_y, T_z) and 6 rotations composed as
/// rotation6() states. Acts on four-vectors as chi' = R_6 chi + T_4; its 5x5 matrix is
/// [R_6 T_4; 0 1]. Class invariant: R_6 is orthogonal with det 1.
class SpacetimePose {
 public:
  /// Identity pose.
  SpacetimePose();
  /// From the 4 translations and the 6 angles (radians). Throws on non-finite input.
  SpacetimePose(const FourVector& translation, const Angles6& angles);

  /// From a 5x5 homogeneous matrix. Throws InvalidArgument unless the last row is (0,0,0,0,1)
  /// and the 4x4 block is a rotation (tolerance 1e-6).
  [[nodiscard]] static SpacetimePose from_matrix(const Matrix5d& m);

  [[nodiscard]] Matrix5d matrix() const;
  [[nodiscard]] const Eigen::Matrix4d& rotation() const { return r_; }
  [[nodiscard]] const FourVector& translation() const { return t_; }
  /// The six angles of the rotation (principal ranges of angles6()).
  [[nodiscard]] Angles6 angles() const;

  /// Composition: (this * other).act(p) == this->act(other.act(p)).
  [[nodiscard]] SpacetimePose operator*(const SpacetimePose& other) const;
  [[nodiscard]] SpacetimePose inverse() const;
  /// chi' = R_6 chi + T_4.
  [[nodiscard]] FourVector act(const FourVector& chi) const;

  /// The spatial part as an SE(3) pose: rotation R_xy(psi) R_xz(theta) R_yz(phi) of this pose's
  /// spatial angles and translation (T_x, T_y, T_z).
  [[nodiscard]] Eigen::Isometry3d se3() const;

 private:
  SpacetimePose(const Eigen::Matrix4d& r, const FourVector& t) : r_(r), t_(t) {}
  Eigen::Matrix4d r_;
  FourVector t_;
};

}  // namespace nav4d::spacetime
