/// @file
/// @brief The 10-DoF pose, Eq. (3).
#include "nav4d/spacetime/spacetime_pose.hpp"

#include <cmath>

#include "nav4d/core/check.hpp"
#include "nav4d/core/error.hpp"
#include "nav4d/core/format.hpp"

namespace nav4d::spacetime {

SpacetimePose::SpacetimePose() : r_(Eigen::Matrix4d::Identity()), t_(FourVector::Zero()) {}

SpacetimePose::SpacetimePose(const FourVector& translation, const Angles6& angles)
    : r_(rotation6(angles)), t_(translation) {
  require_finite("pose translation", translation);
}

SpacetimePose SpacetimePose::from_matrix(const Matrix5d& m) {
  require_finite("5x5 pose matrix", m);
  const double bottom = (m.row(4) - Eigen::Matrix<double, 1, 5>(0, 0, 0, 0, 1)).norm();
  if (bottom > 1e-12) {
    throw InvalidArgument("5x5 pose matrix: last row must be (0, 0, 0, 0, 1); deviation " + fmt_num(bottom));
  }
  const Eigen::Matrix4d r = m.topLeftCorner<4, 4>();
  (void)angles6(r);  // validates the rotation block
  return {r, m.block<4, 1>(0, 4)};
}

Matrix5d SpacetimePose::matrix() const {
  Matrix5d m = Matrix5d::Identity();
  m.topLeftCorner<4, 4>() = r_;
  m.block<4, 1>(0, 4) = t_;
  return m;
}

Angles6 SpacetimePose::angles() const { return angles6(r_); }

SpacetimePose SpacetimePose::operator*(const SpacetimePose& other) const { return {r_ * other.r_, r_ * other.t_ + t_}; }

SpacetimePose SpacetimePose::inverse() const {
  const Eigen::Matrix4d rt = r_.transpose();
  return {rt, -rt * t_};
}

FourVector SpacetimePose::act(const FourVector& chi) const {
  require_finite("four-vector", chi);
  return r_ * chi + t_;
}

Eigen::Isometry3d SpacetimePose::se3() const {
  const Angles6 a = angles();
  Eigen::Isometry3d iso = Eigen::Isometry3d::Identity();
  iso.linear() = spatial_rotation(a.psi, a.theta, a.phi);
  iso.translation() = t_.tail<3>();
  return iso;
}

}  // namespace nav4d::spacetime
