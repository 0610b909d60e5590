/// @file
/// @brief The online camera-IMU time offset: the gyro integration against closed forms, the
/// estimator on synthetic rotations with a known shift, bias and noise, a simulated rig whose
/// camera clock lags by a set offset (the shared EuRoC MH_01 window given a wrong offset is in
/// test_vio.cpp).
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <random>

#include "nav4d/core/error.hpp"
#include "nav4d/jobs/jobs.hpp"
#include "nav4d/spacetime/so3.hpp"
#include "nav4d/vio/time_offset.hpp"
#include "nav4d/vio/vio.hpp"
#include "support/temp_dir.hpp"

namespace nav4d::test {
namespace {

constexpr std::int64_t kImuStepNs = 5'000'000;  // 200 Hz

/// Rate about a fixed axis: w(t) = axis * (a + b t) at 200 Hz over [0, 2 s].
std::vector<imu::ImuSample> linear_rate(const Eigen::Vector3d& axis, double a, double b) {
  std::vector<imu::ImuSample> imu;
  for (std::int64_t t = 0; t <= 2'000'000'000; t += kImuStepNs) {
    imu::ImuSample s;
    s.t_ns = t;
    s.gyro_radps = axis * (a + b * static_cast<double>(t) * 1e-9);
    imu.push_back(s);
  }
  return imu;
}

TEST(IntegrateGyro, MatchesTheClosedFormOfARateLinearInTimeAboutOneAxis) {
  const Eigen::Vector3d axis = Eigen::Vector3d(0.3, -0.5, 0.8).normalized();
  const auto imu = linear_rate(axis, 0.4, 1.5);
  // Off the sample grid at both ends: angle = a (t1 - t0) + b (t1^2 - t0^2) / 2.
  const double t0 = 0.3123, t1 = 0.7771;
  const auto r = vio::integrate_gyro(imu, static_cast<std::int64_t>(t0 * 1e9), static_cast<std::int64_t>(t1 * 1e9));
  const double angle = 0.4 * (t1 - t0) + 1.5 * (t1 * t1 - t0 * t0) / 2;
  const Eigen::AngleAxisd aa(r);
  EXPECT_NEAR(aa.angle(), angle, 1e-9);
  EXPECT_NEAR(std::abs(aa.axis().dot(axis)), 1.0, 1e-9);
  // A bias subtracted is a rate subtracted.
  const auto rb =
      vio::integrate_gyro(imu, static_cast<std::int64_t>(t0 * 1e9), static_cast<std::int64_t>(t1 * 1e9), axis * 0.4);
  EXPECT_NEAR(Eigen::AngleAxisd(rb).angle(), 1.5 * (t1 * t1 - t0 * t0) / 2, 1e-9);
  // An empty span is no rotation; spans compose.
  EXPECT_TRUE(vio::integrate_gyro(imu, 500'000'000, 500'000'000).isIdentity(0.0));
  const auto r01 = vio::integrate_gyro(imu, 100'000'000, 400'000'000);
  const auto r12 = vio::integrate_gyro(imu, 400'000'000, 1'300'000'000);
  EXPECT_LT((r01 * r12 - vio::integrate_gyro(imu, 100'000'000, 1'300'000'000)).norm(), 1e-12);
}

/// Three-axis sinusoidal rates (as a hand-held rig), with the rotations a camera whose frames
/// are stamped `offset_s` early would see, plus a gyro bias and noise on the vision side.
struct Synthetic {
  std::vector<imu::ImuSample> imu;
  std::vector<std::int64_t> stamps;
  std::vector<Eigen::Matrix3d> vision;  // between stamps k - 1 and k
};

Synthetic synthetic(double offset_s, const Eigen::Vector3d& bias, double noise_rad, double amplitude, unsigned seed) {
  Synthetic s;
  const auto rate = [&](double t) {
    return Eigen::Vector3d(amplitude * std::sin(2.1 * t), amplitude * 0.7 * std::sin(3.3 * t + 1.0),
                           0.3 + amplitude * 0.5 * std::cos(1.7 * t));
  };
  for (std::int64_t t = 0; t <= 40'000'000'000; t += kImuStepNs) {
    imu::ImuSample m;
    m.t_ns = t;
    m.gyro_radps = rate(static_cast<double>(t) * 1e-9) + bias;
    s.imu.push_back(m);
  }
  std::mt19937 rng(seed);
  std::normal_distribution<double> n(0.0, noise_rad);
  const auto truth = [&](double t0, double t1) {  // the true rotation, finely integrated
    Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
    const int steps = 200;
    for (int i = 0; i < steps; ++i) {
      const double t = t0 + (t1 - t0) * (i + 0.5) / steps;
      q = q * spacetime::exp_so3(rate(t) * (t1 - t0) / steps);
    }
    return q.toRotationMatrix();
  };
  for (int k = 0; k <= 600; ++k) {
    const std::int64_t stamp = 1'000'000'000 + std::int64_t{k} * 50'000'000;  // 20 Hz from t = 1 s
    s.stamps.push_back(stamp);
    if (k == 0) continue;
    // Taken offset_s after the stamps say.
    const double t0 = static_cast<double>(s.stamps[static_cast<std::size_t>(k - 1)]) * 1e-9 + offset_s;
    const double t1 = static_cast<double>(stamp) * 1e-9 + offset_s;
    s.vision.push_back(truth(t0, t1) * spacetime::exp_so3(Eigen::Vector3d(n(rng), n(rng), n(rng))).toRotationMatrix());
  }
  return s;
}

TEST(TimeOffsetEstimator, RecoversAKnownShiftBesideAGyroBiasAndSaysHowWellItKnowsIt) {
  for (const double offset : {0.0, 0.023, -0.041}) {
    SCOPED_TRACE(offset);
    const Synthetic s = synthetic(offset, Eigen::Vector3d(0.01, -0.02, 0.005), 0.0005, 1.0, 7);
    vio::TimeOffsetEstimator est(s.imu);
    for (std::size_t k = 1; k < s.stamps.size(); ++k) {
      est.add(s.stamps[k - 1], s.stamps[k], s.vision[k - 1]);
      if (k == 30) {
        EXPECT_FALSE(est.estimate());  // fewer pairs than min_pairs
      }
    }
    ASSERT_TRUE(est.estimate());
    const auto& e = *est.estimate();
    EXPECT_NEAR(e.offset_s, offset, 0.0005);
    EXPECT_GT(e.sigma_s, 0.0);
    EXPECT_LT(e.sigma_s, 0.0005);
    EXPECT_LT(std::abs(e.offset_s - offset), 5 * e.sigma_s + 1e-4);
    EXPECT_GE(e.pairs, 590U);  // the window of 30 s holds 600 pairs, all inliers
  }
}

TEST(TimeOffsetEstimator, AConstantRateLeavesTheShiftOpenAndGrossOutliersAreLeftOut) {
  // Turning at a constant rate: any shift fits; the estimate must not claim to know it.
  const Synthetic flat = synthetic(0.02, Eigen::Vector3d::Zero(), 0.002, 0.0, 3);
  vio::TimeOffsetEstimator est(flat.imu);
  for (std::size_t k = 1; k < flat.stamps.size(); ++k) est.add(flat.stamps[k - 1], flat.stamps[k], flat.vision[k - 1]);
  if (est.estimate()) {
    EXPECT_GT(est.estimate()->sigma_s, 0.01);
  }
  // One pair in ten replaced by a wrong rotation (a bad PnP): the estimate holds.
  Synthetic s = synthetic(0.015, Eigen::Vector3d::Zero(), 0.002, 1.0, 5);
  for (std::size_t k = 0; k < s.vision.size(); k += 10) {
    s.vision[k] = Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitX()).toRotationMatrix();
  }
  vio::TimeOffsetEstimator robust(s.imu);
  for (std::size_t k = 1; k < s.stamps.size(); ++k) robust.add(s.stamps[k - 1], s.stamps[k], s.vision[k - 1]);
  ASSERT_TRUE(robust.estimate());
  EXPECT_NEAR(robust.estimate()->offset_s, 0.015, 0.001);
  EXPECT_LE(robust.estimate()->pairs, 545U);
}

TEST(TimeOffsetSettings, RejectsWhatCannotWork) {
  vio::TimeOffsetSettings s;
  s.search_s = 0;
  EXPECT_THROW(s.validate(), InvalidArgument);
  s = {};
  s.min_pairs = 3;
  EXPECT_THROW(s.validate(), InvalidArgument);
  s = {};
  s.every_frames = 0;
  EXPECT_THROW(s.validate(), InvalidArgument);
  // The VIO's settings check theirs too: a run with a bad one stops before it starts.
  vio::VioSettings v;
  v.time_offset.min_pairs = 3;
  EXPECT_THROW(v.validate(), InvalidArgument);
}

/// A simulated hand-held rig whose camera stamps lag the IMU's clock by `true_s`.
nlohmann::json run_with_offset(double true_s, bool estimate) {
  jobs::RunOptions o;
  sim::MotionSettings m;
  m.seed = 11;
  m.duration_s = 15.0;
  m.camera_time_offset_s = true_s;
  o.default_motion = m;
  o.vio.estimate_time_offset = estimate;
  o.out_dir = fresh_dir();
  o.settings.c = 299792458.0;
  o.report = false;
  return runfolder::to_json(jobs::run(o).summary);
}

TEST(SimulatedVio, ACameraClockOffByASetOffsetIsRecoveredOnline) {
  for (const double true_s : {0.02, -0.02}) {
    SCOPED_TRACE(true_s);
    const auto est = run_with_offset(true_s, true);
    const auto& v = est["vio"];
    EXPECT_TRUE(v["camera_time_offset_estimated"].get<bool>());
    EXPECT_NEAR(v["camera_time_offset_s"].get<double>(), true_s, 0.002);
    EXPECT_GT(v["camera_time_offset_sigma_s"].get<double>(), 0.0);
    EXPECT_LT(est["accuracy"]["ate_percent_of_distance"].get<double>(), 0.5);
  }
  // Left at zero, the same offset costs accuracy.
  const auto ignored = run_with_offset(0.02, false);
  EXPECT_FALSE(ignored["vio"]["camera_time_offset_estimated"].get<bool>());
  EXPECT_EQ(ignored["vio"]["camera_time_offset_s"].get<double>(), 0.0);
}

}  // namespace
}  // namespace nav4d::test
