/// @file
/// @brief Eq. (4) Gamma and Eq. (9) boost: closed forms and group properties.
#include "nav4d/spacetime/lorentz.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <limits>

#include "nav4d/core/error.hpp"
#include "nav4d/spacetime/metric.hpp"
#include "support/samples.hpp"

namespace nav4d::spacetime {
namespace {

using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

TEST(LorentzFactor, ClosedForms) {
  EXPECT_EQ(lorentz_factor(0.0, 1.0), 1.0);
  EXPECT_NEAR(lorentz_factor(0.6, 1.0), 1.25, 1e-15);
  EXPECT_NEAR(lorentz_factor(0.8, 1.0), 5.0 / 3.0, 1e-15);
  EXPECT_NEAR(lorentz_factor(0.6 * kSpeedOfLightSI, kSpeedOfLightSI), 1.25, 1e-14);
  // beta = 0.999999: Gamma = 1/sqrt((1 - beta)(1 + beta)) = 707.10696...
  EXPECT_NEAR(lorentz_factor(0.999999, 1.0), 1.0 / std::sqrt(1e-6 * 1.999999), 1e-6);
}

TEST(LorentzFactor, MinusOneHasNoCancellation) {
  for (double b : test::beta_samples()) {
    const double g = lorentz_factor(b, 1.0);
    const double gm1 = lorentz_factor_minus_one(b, 1.0);
    SCOPED_TRACE(b);
    EXPECT_GE(gm1, 0.0);
    if (b > 1e-3) {
      EXPECT_NEAR(gm1, g - 1.0, 1e-12 * g);
    }
    // Series b^2/2 + 3 b^4 / 8 for small speeds, where g - 1 rounds to 0.
    if (b < 1e-3 && b > 0) {
      EXPECT_NEAR(gm1 / (b * b / 2 + 3 * b * b * b * b / 8), 1.0, 1e-12);
    }
  }
  EXPECT_GT(lorentz_factor_minus_one(1e-12, 1.0), 0.0);
  EXPECT_EQ(lorentz_factor(1e-12, 1.0) - 1.0, 0.0);  // the naive form loses it entirely
}

TEST(LorentzFactor, RapidityRoundTrip) {
  for (double b : test::beta_samples()) {
    SCOPED_TRACE(b);
    const double w = rapidity(b * 3.0, 3.0);
    EXPECT_NEAR(std::tanh(w), b, 1e-15);
    EXPECT_NEAR(lorentz_factor_from_rapidity(w) / lorentz_factor(b * 3.0, 3.0), 1.0, 1e-9);
  }
}

TEST(LorentzFactor, RejectsUndefinedSpeeds) {
  EXPECT_THAT([] { (void)lorentz_factor(1.0, 1.0); },
              ThrowsMessage<SuperluminalError>(HasSubstr("must be < c = 1 m/s")));
  EXPECT_THAT([] { (void)lorentz_factor(3.1e8, kSpeedOfLightSI); },
              ThrowsMessage<SuperluminalError>(HasSubstr("|v| = 3.1e+08 m/s")));
  EXPECT_THROW((void)lorentz_factor(std::numeric_limits<double>::quiet_NaN(), 1.0), InvalidArgument);
  EXPECT_THROW((void)lorentz_factor(std::numeric_limits<double>::infinity(), 1.0), InvalidArgument);
  EXPECT_THROW((void)lorentz_factor(-0.1, 1.0), InvalidArgument);
  EXPECT_THAT([] { (void)lorentz_factor(0.1, 0.0); },
              ThrowsMessage<InvalidArgument>(HasSubstr("speed of light c = 0")));
  EXPECT_THROW((void)lorentz_factor(Eigen::Vector3d(0.6, 0.6, 0.6), 1.0), SuperluminalError);
  try {
    (void)lorentz_factor(2.0, 1.5);
    FAIL() << "no throw";
  } catch (const SuperluminalError& e) {
    EXPECT_EQ(e.speed(), 2.0);
    EXPECT_EQ(e.c(), 1.5);
  }
}

TEST(Boost, IsALorentzTransformation) {
  const Eigen::Matrix4d eta = minkowski_metric();
  for (double b : test::beta_samples()) {
    for (const auto& n : test::direction_samples()) {
      const Eigen::Vector3d v = b * 2.0 * n;
      const Eigen::Matrix4d l = boost(v, 2.0);
      const double g = l(0, 0);
      SCOPED_TRACE(::testing::Message() << "beta=" << b << " n=" << n.transpose());
      // Entries grow like Gamma^2; tolerances scale with it.
      const double tol = 1e-13 * g * g;
      EXPECT_LT((l.transpose() * eta * l - eta).cwiseAbs().maxCoeff(), tol);
      EXPECT_NEAR(l.determinant(), 1.0, 1e-12 * g * g * g * g);
      EXPECT_LT((l * boost(-v, 2.0) - Eigen::Matrix4d::Identity()).cwiseAbs().maxCoeff(), tol);
      EXPECT_EQ(l, l.transpose());
      EXPECT_TRUE(l.allFinite());
    }
  }
}

TEST(Boost, AtRestIsIdentity) { EXPECT_EQ(boost(Eigen::Vector3d::Zero(), 1.0), Eigen::Matrix4d::Identity()); }

TEST(Boost, AlongXIsTextbookMatrix) {
  for (double b : test::beta_samples()) {
    const double g = 1.0 / std::sqrt(1.0 - b * b);
    Eigen::Matrix4d expected;
    expected << g, -g * b, 0, 0, -g * b, g, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1;
    SCOPED_TRACE(b);
    EXPECT_LT((boost(Eigen::Vector3d(b, 0, 0), 1.0) - expected).cwiseAbs().maxCoeff(), 1e-9 * g);
  }
}

TEST(Boost, MatchesPrintedEntriesOfEq9) {
  const Eigen::Vector3d v(0.2, -0.3, 0.4);
  const double c = 1.0;
  const double g = 1.0 / std::sqrt(1.0 - v.squaredNorm());
  const Eigen::Matrix4d l = boost(v, c);
  EXPECT_NEAR(l(0, 0), g, 1e-15);
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(l(0, i + 1), -g * v(i) / c, 1e-15);
    EXPECT_NEAR(l(i + 1, 0), -g * v(i) / c, 1e-15);
    for (int j = 0; j < 3; ++j) {
      const double printed = (i == j ? 1.0 : 0.0) + (g - 1.0) * v(i) * v(j) / v.squaredNorm();
      EXPECT_NEAR(l(i + 1, j + 1), printed, 1e-15);
    }
  }
}

TEST(Boost, CollinearBoostsAddRapidities) {
  for (const auto& n : test::direction_samples()) {
    for (double b1 : {1e-4, 0.3, 0.9}) {
      for (double b2 : {1e-12, 0.5, 0.99}) {
        const double w = std::atanh(b1) + std::atanh(b2);
        const Eigen::Matrix4d composed = boost(b1 * n, 1.0) * boost(b2 * n, 1.0);
        const Eigen::Matrix4d direct = boost(std::tanh(w) * n, 1.0);
        const double g = direct(0, 0);
        SCOPED_TRACE(::testing::Message() << b1 << " + " << b2);
        EXPECT_LT((composed - direct).cwiseAbs().maxCoeff(), 1e-12 * g * g);
      }
    }
  }
}

TEST(Boost, RejectsNonFiniteAndSuperluminal) {
  EXPECT_THROW((void)boost(Eigen::Vector3d(1.0, 0, 0), 1.0), SuperluminalError);
  EXPECT_THROW((void)boost(Eigen::Vector3d(std::nan(""), 0, 0), 1.0), InvalidArgument);
}

TEST(RelativeVelocity, CollinearIsEinsteinSubtraction) {
  const Eigen::Vector3d u(0.8, 0, 0);
  const Eigen::Vector3d v(0.5, 0, 0);
  const double expected = (0.8 - 0.5) / (1 - 0.8 * 0.5);
  EXPECT_NEAR(relative_velocity(u, v, 1.0).x(), expected, 1e-14);
  EXPECT_LT(relative_velocity(Eigen::Vector3d(0, 0.99, 0), Eigen::Vector3d(-0.99, 0, 0), 1.0).norm(), 1.0);
}

}  // namespace
}  // namespace nav4d::spacetime
