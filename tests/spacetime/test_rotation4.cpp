/// @file
/// @brief The rotation table: printed maps, orthogonality, R_6 order and its decomposition.
#include "nav4d/spacetime/rotation4.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <cmath>

#include "nav4d/core/error.hpp"
#include "nav4d/spacetime/metric.hpp"
#include "support/samples.hpp"

namespace nav4d::spacetime {
namespace {

/// Applies a rotation to (zeta, x, y, z).
FourVector apply(const Eigen::Matrix4d& r, double zeta, double x, double y, double z) {
  return r * FourVector(zeta, x, y, z);
}

// Each printed matrix (x, y, z, zeta order) maps its two named coordinates as follows; we check
// the map on the named coordinates, not matrix positions, so the re-indexing cannot hide a sign.
TEST(RotationTable, PrintedMapsOnNamedCoordinates) {
  const double a = 0.7;
  const double c = std::cos(a);
  const double s = std::sin(a);
  const FourVector p(0.5, 1.0, 2.0, 3.0);  // zeta, x, y, z
  // R_xy(psi): x' = c x - s y, y' = s x + c y.
  EXPECT_TRUE(apply(rot_xy(a), 0.5, 1, 2, 3).isApprox(FourVector(0.5, c - 2 * s, s + 2 * c, 3)));
  // R_xz(theta): x' = c x + s z, z' = -s x + c z.
  EXPECT_TRUE(apply(rot_xz(a), 0.5, 1, 2, 3).isApprox(FourVector(0.5, c + 3 * s, 2, -s + 3 * c)));
  // R_yz(phi): y' = c y - s z, z' = s y + c z.
  EXPECT_TRUE(apply(rot_yz(a), 0.5, 1, 2, 3).isApprox(FourVector(0.5, 1, 2 * c - 3 * s, 2 * s + 3 * c)));
  // R_zeta,z(psi'): rows z, zeta of the printed matrix: z' = c z + s zeta, zeta' = -s z + c zeta.
  EXPECT_TRUE(apply(rot_zeta_z(a), 0.5, 1, 2, 3).isApprox(FourVector(-3 * s + 0.5 * c, 1, 2, 3 * c + 0.5 * s)));
  // R_zeta,y(theta'): y' = c y + s zeta, zeta' = -s y + c zeta.
  EXPECT_TRUE(apply(rot_zeta_y(a), 0.5, 1, 2, 3).isApprox(FourVector(-2 * s + 0.5 * c, 1, 2 * c + 0.5 * s, 3)));
  // R_zeta,x(phi'): x' = c x - s zeta, zeta' = s x + c zeta.
  EXPECT_TRUE(apply(rot_zeta_x(a), 0.5, 1, 2, 3).isApprox(FourVector(s + 0.5 * c, c - 0.5 * s, 2, 3)));
  (void)p;
}

TEST(RotationTable, AllSixAreOrthogonalWithUnitDeterminant) {
  for (double a : test::angle_samples()) {
    for (const Eigen::Matrix4d& r : {rot_xy(a), rot_xz(a), rot_yz(a), rot_zeta_z(a), rot_zeta_y(a), rot_zeta_x(a)}) {
      SCOPED_TRACE(a);
      EXPECT_LT((r.transpose() * r - Eigen::Matrix4d::Identity()).norm(), 1e-14);
      EXPECT_NEAR(r.determinant(), 1.0, 1e-14);
    }
  }
}

TEST(RotationTable, SpatialThreeAreYawPitchRoll) {
  for (double psi : test::angle_samples()) {
    for (double theta : {0.0, 1e-8, 0.4, -1.1}) {
      for (double phi : {0.0, -0.5, 2.0}) {
        const Eigen::Matrix3d expected =
            (Eigen::AngleAxisd(psi, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(theta, Eigen::Vector3d::UnitY()) *
             Eigen::AngleAxisd(phi, Eigen::Vector3d::UnitX()))
                .toRotationMatrix();
        EXPECT_LT((spatial_rotation(psi, theta, phi) - expected).norm(), 1e-14);
        // The spatial rotations leave zeta alone.
        EXPECT_EQ((rot_xy(psi) * rot_xz(theta) * rot_yz(phi)).row(kZeta), Eigen::RowVector4d(1, 0, 0, 0));
        const Eigen::Vector3d ypr = yaw_pitch_roll(expected);
        EXPECT_LT((spatial_rotation(ypr(0), ypr(1), ypr(2)) - expected).norm(), 1e-12);
        // The quaternion form gives the same angles, for q and -q and unnormalised q.
        const Eigen::Quaterniond q(expected);
        EXPECT_LT((yaw_pitch_roll(q) - ypr).norm(), 1e-12);
        EXPECT_LT((yaw_pitch_roll(Eigen::Quaterniond(-2.0 * q.coeffs())) - ypr).norm(), 1e-12);
      }
    }
  }
}

TEST(Rotation6, OrderIsZetaPlanesAfterSpatial) {
  const Angles6 a{0.3, -0.2, 0.1, 0.05, -0.04, 0.02};
  const Eigen::Matrix4d expected = rot_zeta_z(a.psi_p) * rot_zeta_y(a.theta_p) * rot_zeta_x(a.phi_p) * rot_xy(a.psi) *
                                   rot_xz(a.theta) * rot_yz(a.phi);
  EXPECT_EQ(rotation6(a), expected);
}

TEST(Rotation6, AnglesRoundTrip) {
  for (double x : {0.0, 1e-8, 0.3, -0.9, 1.2}) {
    const Angles6 a{x, -0.5 * x, 0.7 * x, 0.4 * x, -0.3 * x, 0.2 * x};
    const Angles6 b = angles6(rotation6(a));
    SCOPED_TRACE(x);
    EXPECT_NEAR(b.psi, a.psi, 1e-12);
    EXPECT_NEAR(b.theta, a.theta, 1e-12);
    EXPECT_NEAR(b.phi, a.phi, 1e-12);
    EXPECT_NEAR(b.psi_p, a.psi_p, 1e-12);
    EXPECT_NEAR(b.theta_p, a.theta_p, 1e-12);
    EXPECT_NEAR(b.phi_p, a.phi_p, 1e-12);
  }
}

TEST(Rotation6, RejectsNonRotations) {
  EXPECT_THAT([] { (void)angles6(2.0 * Eigen::Matrix4d::Identity()); },
              ::testing::ThrowsMessage<InvalidArgument>(::testing::HasSubstr("must be a rotation")));
  EXPECT_THROW((void)rot_xy(std::nan("")), InvalidArgument);
  EXPECT_THROW((void)yaw_pitch_roll(-Eigen::Matrix3d::Identity()), InvalidArgument);
  EXPECT_THROW((void)yaw_pitch_roll(Eigen::Quaterniond(0, 0, 0, 0)), InvalidArgument);
}

}  // namespace
}  // namespace nav4d::spacetime
