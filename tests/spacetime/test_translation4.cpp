/// @file
/// @brief Eq. (7) literal 5x5 translation, Eq. (8) T_zeta, Eq. (11) shifted angles, tau readings.
#include "nav4d/spacetime/translation4.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "nav4d/core/error.hpp"
#include "nav4d/spacetime/lorentz.hpp"

namespace nav4d::spacetime {
namespace {

TEST(HomogeneousTranslation4, IsPrintedMatrix) {
  const FourVector t(0.5, 1.0, 2.0, 3.0);
  Matrix5d expected;
  expected << 1, 0, 0, 0, 0.5,  //
      0, -1, 0, 0, 1.0,         //
      0, 0, -1, 0, 2.0,         //
      0, 0, 0, -1, 3.0,         //
      0, 0, 0, 0, 1;
  EXPECT_EQ(homogeneous_translation4(t), expected);
}

TEST(HomogeneousTranslation4, ActsAsParityThenTranslation) {
  const FourVector t(0.5, 1.0, 2.0, 3.0);
  const FourVector p(10, 20, 30, 40);
  EXPECT_EQ(apply_homogeneous(homogeneous_translation4(t), p), FourVector(10.5, -19, -28, -37));
  Matrix5d parity = Matrix5d::Identity();
  parity.topLeftCorner<4, 4>() = minkowski_metric();
  EXPECT_EQ(homogeneous_translation4(t), pure_translation4(t) * parity);
  // Applied twice, the literal matrix undoes the spatial translation: a parity, not a translation.
  const Matrix5d twice = homogeneous_translation4(t) * homogeneous_translation4(t);
  EXPECT_EQ(apply_homogeneous(twice, p), FourVector(11, 20, 30, 40));
  EXPECT_EQ(apply_homogeneous(pure_translation4(t), p), FourVector(10.5, 21, 32, 43));
}

TEST(TemporalTranslation, Eq8) {
  EXPECT_DOUBLE_EQ(temporal_translation(1.0, Eigen::Vector3d(3, 4, 0)), 5.0);
  EXPECT_DOUBLE_EQ(temporal_translation(1.25, Eigen::Vector3d(0, 0, 2)), 2.5);
  EXPECT_DOUBLE_EQ(temporal_translation(0.0, Eigen::Vector3d(3, 4, 0)), 0.0);
  EXPECT_THROW((void)temporal_translation(-1.0, Eigen::Vector3d::Zero()), InvalidArgument);
}

TEST(TauReadings, GammaAndGammaMinusOne) {
  const Eigen::Vector3d v(0.6, 0, 0);
  EXPECT_NEAR(tau_gamma(v, 1.0, TauReading::kGamma), 1.25, 1e-15);
  EXPECT_NEAR(tau_gamma(v, 1.0, TauReading::kGammaMinusOne), 0.25, 1e-15);
  EXPECT_EQ(tau_gamma(Eigen::Vector3d::Zero(), 1.0, TauReading::kGamma), 1.0);
  EXPECT_EQ(tau_gamma(Eigen::Vector3d::Zero(), 1.0, TauReading::kGammaMinusOne), 0.0);
  // tau = Gamma is the time-time component of the boost of Eq. (9).
  EXPECT_EQ(tau_gamma(v, 1.0, TauReading::kGamma), boost(v, 1.0)(0, 0));
  EXPECT_THROW((void)tau_gamma(Eigen::Vector3d(1, 0, 0), 1.0, TauReading::kGamma), SuperluminalError);
}

TEST(TemporalShiftedAngles, Eq11) {
  const Eigen::Vector3d a(0.1, -0.2, 0.3);
  EXPECT_TRUE(temporal_shifted_angles(a, 1.0).isApprox(2.0 * a));
  EXPECT_TRUE(temporal_shifted_angles(a, 0.0).isApprox(a));
  EXPECT_TRUE(temporal_shifted_angles(a, 0.25).isApprox(1.25 * a));
  EXPECT_THROW((void)temporal_shifted_angles(a, std::nan("")), InvalidArgument);
}

}  // namespace
}  // namespace nav4d::spacetime
