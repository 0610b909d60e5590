/// @file
/// @brief Strapdown ESKF: SO(3) helpers, closed-form motions, updates.
#include "nav4d/imu/ins_filter.hpp"
#include "nav4d/spacetime/so3.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "nav4d/core/error.hpp"

namespace nav4d::imu {

using spacetime::exp_so3;
using spacetime::log_so3;
using spacetime::skew;
namespace {

constexpr double kG = 9.80665;

TEST(So3, ExpLogRoundTripIncludingSmallAndNearPi) {
  for (const Eigen::Vector3d& w :
       {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(1e-9, -2e-9, 0), Eigen::Vector3d(0.3, -0.2, 0.1),
        Eigen::Vector3d(0, 0, 3.1), Eigen::Vector3d(1.5, 1.5, -1.0)}) {
    SCOPED_TRACE(w.transpose());
    EXPECT_LT((log_so3(exp_so3(w)) - w).norm(), 1e-12);
    EXPECT_NEAR(exp_so3(w).norm(), 1.0, 1e-15);
  }
  EXPECT_TRUE(skew(Eigen::Vector3d(1, 2, 3)) * Eigen::Vector3d(4, 5, 6) ==
              Eigen::Vector3d(1, 2, 3).cross(Eigen::Vector3d(4, 5, 6)));
}

TEST(So3, SeriesBranchMatchesClosedFormAcrossItsBound) {
  // exp_so3 switches from the Taylor series to sin/cos at |w| = 0.05 rad.
  for (double n : {1e-6, 1e-3, 0.02, 0.0499999, 0.0500001, 0.2}) {
    const Eigen::Vector3d w = n * Eigen::Vector3d(0.48, -0.6, 0.64);  // unit axis
    const Eigen::Quaterniond closed(Eigen::AngleAxisd(n, w / n));
    SCOPED_TRACE(n);
    EXPECT_LT((exp_so3(w).coeffs() - closed.coeffs()).cwiseAbs().maxCoeff(), 2e-16);
  }
}

TEST(NavState, BoxPlusMinusRoundTrip) {
  NavState a;
  a.p = {1, 2, 3};
  a.v = {0.1, 0.2, 0.3};
  a.q = exp_so3(Eigen::Vector3d(0.2, -0.1, 0.7));
  a.bg = {1e-3, 0, 0};
  a.ba = {0, 0.02, 0};
  ErrorState d;
  d << 0.1, -0.2, 0.3, 0.01, 0.02, -0.03, 0.004, -0.005, 0.006, 1e-4, 2e-4, 3e-4, 1e-3, -1e-3, 2e-3;
  EXPECT_LT((boxminus(boxplus(a, d), a) - d).norm(), 1e-12);
}

InsSettings quiet_settings() {
  InsSettings s;
  s.noise.gyro_noise_density = 1e-6;
  s.noise.accel_noise_density = 1e-5;
  return s;
}

TEST(InsFilter, StationaryLevelSensorStaysPut) {
  InsFilter f(quiet_settings());
  NavState x0;
  f.initialize(x0);
  const double dt = 0.005;
  for (int i = 1; i <= 2000; ++i) {
    ImuSample s{static_cast<std::int64_t>(i) * 5'000'000, Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0, kG)};
    f.integrate(s, dt);
    if (i % 4 == 0) f.propagate_covariance();
  }
  EXPECT_LT(f.state().p.norm(), 1e-9);
  EXPECT_LT(f.state().v.norm(), 1e-9);
  EXPECT_TRUE(f.covariance().allFinite());
}

TEST(InsFilter, ConstantRateSpinMatchesClosedForm) {
  InsFilter f(quiet_settings());
  f.initialize(NavState{});
  const Eigen::Vector3d w(0.1, -0.2, 0.5);
  const double dt = 0.005;
  const int n = 2000;  // 10 s
  for (int i = 0; i <= n; ++i) {
    // At rest in the world, the accelerometer reads R^T (0, 0, g) along the spin.
    const Eigen::Quaterniond q = exp_so3(w * (i * dt));
    ImuSample s{static_cast<std::int64_t>(i) * 5'000'000, w, q.conjugate() * Eigen::Vector3d(0, 0, kG)};
    f.integrate(s, i == 0 ? 0.0 : dt);
  }
  const Eigen::Quaterniond expected = exp_so3(w * (n * dt));
  EXPECT_LT(log_so3(f.state().q * expected.conjugate()).norm(), 1e-9);
  // Midpoint integration of the specific force along the spin: position error O(dt^2).
  EXPECT_LT(f.state().p.norm(), 5e-3);
}

TEST(InsFilter, ConstantAccelerationMatchesClosedForm) {
  InsFilter f(quiet_settings());
  f.initialize(NavState{});
  const Eigen::Vector3d a(0.3, -0.1, 0.05);
  const double dt = 0.005;
  const int n = 1000;
  for (int i = 0; i <= n; ++i) {
    ImuSample s{static_cast<std::int64_t>(i) * 5'000'000, Eigen::Vector3d::Zero(), a + Eigen::Vector3d(0, 0, kG)};
    f.integrate(s, i == 0 ? 0.0 : dt);
  }
  const double t = n * dt;
  EXPECT_LT((f.state().v - a * t).norm(), 1e-9);
  EXPECT_LT((f.state().p - 0.5 * a * t * t).norm(), 1e-9);
}

TEST(InsFilter, ZeroVelocityUpdateRemovesVelocityAndGatesOutliers) {
  InsSettings s = quiet_settings();
  InsFilter f(s);
  NavState x0;
  x0.v = {0.05, 0, 0};
  f.initialize(x0);
  EXPECT_TRUE(f.update_zero_velocity());
  // Closed form: equal prior and measurement variances (0.01^2) halve the velocity.
  EXPECT_NEAR(f.state().v.x(), 0.025, 1e-12);
  for (int i = 0; i < 20; ++i) EXPECT_TRUE(f.update_zero_velocity());
  EXPECT_LT(f.state().v.norm(), 0.003);
  // A 10 m/s "rest" with tight covariance is implausible: the gate rejects it unless forced.
  x0.v = {10, 0, 0};
  InsFilter g(s);
  g.initialize(x0);
  EXPECT_FALSE(g.update_zero_velocity());
  EXPECT_TRUE(g.update_zero_velocity(true));
}

TEST(InsFilter, ZeroRateUpdateEstimatesGyroBias) {
  InsFilter f(InsSettings{});
  f.initialize(NavState{});
  const Eigen::Vector3d bias(0.003, -0.002, 0.001);
  for (int i = 0; i < 50; ++i) f.update_zero_rate(bias, 0.02);
  EXPECT_LT((f.state().bg - bias).norm(), 2e-4);
}

TEST(InsFilter, MagnetometerHeadingCorrectsYawAndRejectsDisturbances) {
  InsSettings s;
  s.mag_heading_sigma_rad = 0.02;
  InsFilter f(s);
  const Eigen::Vector3d b_world(0, 20, -43);
  NavState x0;
  x0.q = exp_so3(Eigen::Vector3d(0, 0, 0.1));  // 0.1 rad yaw error: truth is identity
  f.initialize(x0);
  f.set_mag_reference(b_world);
  for (int i = 0; i < 20; ++i) EXPECT_EQ(f.update_mag_heading(b_world), MagDecision::kUsed);
  EXPECT_LT(std::abs(log_so3(f.state().q).z()), 0.01);
  EXPECT_EQ(f.update_mag_heading(2.0 * b_world), MagDecision::kRejectedNorm);
  const Eigen::Vector3d dipped(0, 40, -20);  // same norm class, wrong dip
  EXPECT_EQ(f.update_mag_heading(dipped * (b_world.norm() / dipped.norm())), MagDecision::kRejectedDip);
}

TEST(InsFilter, AttitudeStaysUnitOverAnHourOfSteps) {
  // The strapdown step renormalises with one Newton step instead of a square root: over 720 000
  // steps of an irregular spin the norm must stay 1 to rounding, not drift.
  InsFilter f(quiet_settings());
  f.initialize(NavState{});
  const double dt = 0.005;
  for (int i = 0; i <= 720'000; ++i) {
    const double t = i * dt;
    const Eigen::Vector3d w(0.7 * std::sin(0.3 * t), 0.5 * std::cos(1.1 * t), 1.3 * std::sin(0.05 * t));
    f.integrate(ImuSample{static_cast<std::int64_t>(i) * 5'000'000, w, Eigen::Vector3d(0, 0, kG)}, i == 0 ? 0.0 : dt);
  }
  EXPECT_NEAR(f.state().q.norm(), 1.0, 1e-14);
}

TEST(InsFilter, InitialAttitudeIsNormalisedAndAZeroQuaternionRejected) {
  InsFilter f(quiet_settings());
  NavState x0;
  x0.q = Eigen::Quaterniond(2.0, 0.0, 0.0, 0.0);
  f.initialize(x0);
  EXPECT_NEAR(f.state().q.norm(), 1.0, 1e-15);
  x0.q = Eigen::Quaterniond(0.0, 0.0, 0.0, 0.0);
  EXPECT_THROW(f.initialize(x0), InvalidArgument);
}

TEST(InsFilter, MagnetometerUsesTheAttitudeOfItsSampleAndScalesWithItsSpan) {
  InsSettings s;
  s.mag_heading_sigma_rad = 0.5;
  const Eigen::Vector3d b_world(0, 20, -43);
  // Truth: identity attitude at the sample; the filter has turned 0.05 rad of yaw since then.
  NavState x0;
  x0.q = exp_so3(Eigen::Vector3d(0, 0, 0.05));
  const Eigen::Quaterniond at_sample = Eigen::Quaterniond::Identity();
  InsFilter a(s);
  a.initialize(x0);
  a.set_mag_reference(b_world);
  // Formed with the sample's own (correct) attitude the innovation is zero: nothing moves.
  EXPECT_EQ(a.update_mag_heading(b_world, &at_sample), MagDecision::kUsed);
  EXPECT_LT(log_so3(a.state().q * x0.q.conjugate()).norm(), 1e-12);
  // The same span of data in one update or in two halves gives the same correction to first order.
  NavState x1;
  x1.q = exp_so3(Eigen::Vector3d(0, 0, 0.05));
  InsFilter one(s);
  InsFilter two(s);
  one.initialize(x1);
  two.initialize(x1);
  one.set_mag_reference(b_world);
  two.set_mag_reference(b_world);
  one.update_mag_heading(b_world, nullptr, 0.04);
  two.update_mag_heading(b_world, nullptr, 0.02);
  two.update_mag_heading(b_world, nullptr, 0.02);
  const double yaw_one = log_so3(one.state().q).z();
  const double yaw_two = log_so3(two.state().q).z();
  EXPECT_LT(yaw_one, 0.05);
  EXPECT_NEAR(yaw_one, yaw_two, 0.05 * 0.05);
  // A longer span carries more information: a larger correction.
  InsFilter shorter(s);
  shorter.initialize(x1);
  shorter.set_mag_reference(b_world);
  shorter.update_mag_heading(b_world, nullptr, 0.02);
  EXPECT_GT(0.05 - yaw_one, 0.05 - log_so3(shorter.state().q).z());
}

TEST(InsFilter, BlockwiseCovariancePropagationEqualsDenseProduct) {
  InsSettings s;
  s.noise.gyro_noise_density = 1e-15;
  s.noise.accel_noise_density = 1e-15;
  s.noise.gyro_random_walk = 1e-15;
  s.noise.accel_random_walk = 1e-15;
  s.gyro_scale_sigma = 0.0;
  InsFilter f(s);
  NavState x0;
  x0.q = exp_so3(Eigen::Vector3d(0.3, -0.2, 1.0));
  f.initialize(x0);
  // Correlate every state with a few updates first.
  (void)f.update_zero_velocity();
  f.update_zero_rate(Eigen::Vector3d(0.001, 0, 0), 0.02);
  const StateCov before = f.covariance();
  for (int i = 1; i <= 4; ++i) {
    f.integrate({i * 5'000'000LL, Eigen::Vector3d(0.2, 0.1, -0.3), Eigen::Vector3d(0.5, -0.4, 9.9)}, 0.005);
  }
  f.propagate_covariance();
  const StateCov& phi = f.last_transition();
  const StateCov dense = phi * before * phi.transpose();
  EXPECT_LT((f.covariance() - dense).cwiseAbs().maxCoeff(), 1e-12 * dense.cwiseAbs().maxCoeff());
}

TEST(InsFilter, SettingsAreValidated) {
  InsSettings s;
  s.zupt_sigma_mps = -1;
  EXPECT_THROW(InsFilter{s}, InvalidArgument);
  InsSettings t;
  t.noise.gyro_noise_density = 0;
  EXPECT_THROW(InsFilter{t}, InvalidArgument);
}

}  // namespace
}  // namespace nav4d::imu
