/// @file
/// @brief Eqs. (1)-(2): metric, interval, four-vector.
#include "nav4d/spacetime/metric.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "nav4d/core/error.hpp"
#include "nav4d/spacetime/lorentz.hpp"
#include "support/samples.hpp"

namespace nav4d::spacetime {
namespace {

TEST(Metric, IsDiagPlusMinusMinusMinus) {
  EXPECT_EQ(minkowski_metric(), Eigen::Vector4d(1, -1, -1, -1).asDiagonal().toDenseMatrix());
}

TEST(Interval, ClosedForm) {
  EXPECT_DOUBLE_EQ(interval(FourVector(5, 3, 4, 0)), 0.0);
  EXPECT_DOUBLE_EQ(interval(FourVector(2, 1, 0, 0)), 3.0);
  EXPECT_DOUBLE_EQ(interval(FourVector(1, 1, 1, 1)), -2.0);
  EXPECT_EQ(classify(FourVector(5, 3, 4, 0)), IntervalKind::kLightlike);
  EXPECT_EQ(classify(FourVector(2, 1, 0, 0)), IntervalKind::kTimelike);
  EXPECT_EQ(classify(FourVector(1, 1, 1, 1)), IntervalKind::kSpacelike);
}

TEST(Interval, InvariantUnderBoosts) {
  const FourVector d(3.0, 0.5, -1.0, 2.0);
  for (double b : test::beta_samples()) {
    for (const auto& n : test::direction_samples()) {
      const Eigen::Matrix4d l = boost(b * n, 1.0);
      const double g = l(0, 0);
      EXPECT_NEAR(interval(l * d), interval(d), 1e-12 * g * g * d.squaredNorm());
    }
  }
}

TEST(FourVector, ZetaIsCTimesT) {
  const FourVector chi = four_vector(2.0, Eigen::Vector3d(1, 2, 3), 1.0);
  EXPECT_EQ(chi, FourVector(2, 1, 2, 3));
  EXPECT_DOUBLE_EQ(four_vector(1.0, Eigen::Vector3d::Zero(), kSpeedOfLightSI)(kZeta), kSpeedOfLightSI);
  EXPECT_THROW((void)four_vector(1.0, Eigen::Vector3d::Zero(), -1.0), InvalidArgument);
  EXPECT_THROW((void)four_vector(std::nan(""), Eigen::Vector3d::Zero(), 1.0), InvalidArgument);
  EXPECT_THROW((void)interval(FourVector(1, std::nan(""), 0, 0)), InvalidArgument);
}

}  // namespace
}  // namespace nav4d::spacetime
