/// @file
/// @brief The 4D positioning pipeline: per-sample Eqs. 4, 8, 11 and the pose; superluminal
/// policy; streaming equals batch; accuracy on the simulator's walks.
#include "nav4d/imu/positioner4d.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "nav4d/core/error.hpp"
#include "nav4d/eval/trajectory_metrics.hpp"
#include "nav4d/io/trajectory_io.hpp"
#include "nav4d/sim/walk_simulator.hpp"
#include "nav4d/spacetime/lorentz.hpp"

namespace nav4d::imu {
namespace {

using ::testing::HasSubstr;

Recording short_walk(std::uint64_t seed = 7, double duration = 40.0) {
  sim::WalkSettings w;
  w.seed = seed;
  w.duration_s = duration;
  return sim::simulate_walk(w);
}

StampedTrajectory truth_of(const Recording& r) {
  StampedTrajectory gt;
  for (const auto& g : r.truth) gt.push_back({g.t_ns, g.p_world, g.q_world_body});
  return gt;
}

TEST(Positioner4D, PerSampleQuantitiesFollowTheEquations) {
  const Recording rec = short_walk();
  PositionerSettings s;
  const Trajectory4D t = run_positioning(rec, s);
  ASSERT_EQ(t.poses.size(), rec.imu.size());
  for (std::size_t i = 1; i < t.poses.size(); i += 97) {
    const Pose4D& p = t.poses[i];
    const Pose4D& prev = t.poses[i - 1];
    SCOPED_TRACE(i);
    // Eq. (4) with the previous step's velocity.
    EXPECT_NEAR(p.gamma, spacetime::lorentz_factor(prev.v.norm(), s.c), 1e-12);
    EXPECT_EQ(p.tau, p.gamma);  // default reading tau = Gamma
    // Eq. (8) with this step's 3D translation.
    EXPECT_NEAR(p.t_zeta, p.tau * (p.p - prev.p).norm(), 1e-12);
    // Eq. (11).
    EXPECT_NEAR(p.angles.psi_p, p.angles.psi * (1 + p.tau), 1e-12);
    EXPECT_NEAR(p.angles.theta_p, p.angles.theta * (1 + p.tau), 1e-12);
    EXPECT_NEAR(p.angles.phi_p, p.angles.phi * (1 + p.tau), 1e-12);
    // zeta = c (t - t0); chi and the pose carry it.
    EXPECT_NEAR(p.zeta, s.c * static_cast<double>(p.t_ns - t.poses[0].t_ns) * 1e-9, 1e-9);
    EXPECT_EQ(p.chi(), spacetime::FourVector(p.zeta, p.p.x(), p.p.y(), p.p.z()));
    EXPECT_LT((p.pose().se3().linear() - p.q_world_body.toRotationMatrix()).norm(), 1e-9);
    EXPECT_NEAR(p.zeta_temporal - prev.zeta_temporal, p.t_zeta, 1e-9);
  }
}

TEST(Positioner4D, GammaMinusOneReadingVanishesAtRest) {
  const Recording rec = short_walk();
  PositionerSettings s;
  s.tau = spacetime::TauReading::kGammaMinusOne;
  const Trajectory4D t = run_positioning(rec, s);
  EXPECT_EQ(t.poses.front().tau, 0.0);
  EXPECT_NEAR(t.poses.front().angles.psi_p, t.poses.front().angles.psi, 1e-15);
  for (const auto& p : t.poses) EXPECT_NEAR(p.tau, p.gamma - 1.0, 1e-12);
}

TEST(Positioner4D, SuperluminalSpeedStopsWithTimeSpeedAndC) {
  const Recording rec = short_walk();
  PositionerSettings s;
  s.c = 0.2;  // the walk moves at 0.35-0.55 m/s
  EXPECT_THAT([&] { (void)run_positioning(rec, s); },
              ::testing::ThrowsMessage<SuperluminalError>(
                  ::testing::AllOf(HasSubstr("at t = "), HasSubstr("reached c = 0.2 m/s"), HasSubstr("--c"))));
  s.superluminal = SuperluminalPolicy::kClamp;
  const Trajectory4D t = run_positioning(rec, s);
  EXPECT_GT(t.stats.superluminal_clamped, 0u);
  std::size_t flagged = 0;
  for (const auto& p : t.poses) {
    EXPECT_TRUE(std::isfinite(p.gamma));
    if (p.flags & kFlagSuperluminal) {
      ++flagged;
      EXPECT_NEAR(p.gamma, spacetime::lorentz_factor((1 - 1e-6) * 0.2, 0.2), 1e-6);
    }
  }
  EXPECT_EQ(flagged, t.stats.superluminal_clamped);
}

TEST(Positioner4D, AStartInMotionIsNotTakenForAGyroBias) {
  // Level, turning about the vertical at 0.5 rad/s (with a wobble) from the first sample: the
  // alignment window's mean rate is motion, not bias, so the heading follows the turn.
  Recording rec;
  rec.source = "turning start";
  for (int i = 0; i <= 500; ++i) {
    ImuSample s;
    s.t_ns = static_cast<std::int64_t>(i) * 10'000'000;
    const double t = i * 0.01;
    s.gyro_radps = {0.0, 0.0, 0.5 + 0.2 * std::sin(2 * M_PI * t)};
    s.accel_mps2 = {0.0, 0.0, 9.80665};
    rec.imu.push_back(s);
  }
  PositionerSettings s;
  s.mode = EstimatorMode::kAhrs;
  s.use_mag = false;
  const Trajectory4D t = run_positioning(rec, s);
  const auto yaw = [](const Pose4D& p) {
    const Eigen::Vector3d x = p.q_world_body * Eigen::Vector3d::UnitX();
    return std::atan2(x.y(), x.x());
  };
  const double turned = std::remainder(yaw(t.poses.back()) - yaw(t.poses.front()), 2 * M_PI);
  const double expected = std::remainder(0.5 * 5.0 + 0.2 / (2 * M_PI) * (1 - std::cos(2 * M_PI * 5.0)), 2 * M_PI);
  EXPECT_NEAR(turned, expected, 0.05);
}

TEST(Positioner4D, AZetaThatOverflowsIsRefusedNamingC) {
  const Recording rec = short_walk();
  PositionerSettings s;
  s.c = 1e308;
  EXPECT_THAT([&] { (void)run_positioning(rec, s); }, ::testing::ThrowsMessage<InvalidArgument>(::testing::AllOf(
                                                          HasSubstr("zeta = c t infinite"), HasSubstr("c = "))));
}

TEST(Positioner4D, StreamingEqualsBatch) {
  const Recording rec = short_walk(3, 20.0);
  PositionerSettings s;
  const Trajectory4D batch = run_positioning(rec, s);
  Positioner4D pos(s, rec.imu_rate_hz(), rec.noise);
  std::vector<Pose4D> out;
  std::size_t mi = 0;
  for (const auto& imu : rec.imu) {
    while (mi < rec.mag.size() && rec.mag[mi].t_ns <= imu.t_ns) pos.push_mag(rec.mag[mi++]);
    pos.push_imu(imu);
    pos.drain(out);  // poses arrive while streaming
  }
  pos.finish();
  pos.drain(out);
  ASSERT_EQ(out.size(), batch.poses.size());
  for (std::size_t i = 0; i < out.size(); i += 101) {
    EXPECT_EQ(out[i].t_ns, batch.poses[i].t_ns);
    EXPECT_EQ(out[i].p, batch.poses[i].p);
  }
}

TEST(Positioner4D, RejectsBadStreams) {
  PositionerSettings s;
  Positioner4D pos(s, 200.0);
  pos.push_imu({1000, Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0, 9.8)});
  EXPECT_THAT(
      [&] {
        pos.push_imu({1000, Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0, 9.8)});
      },
      ::testing::ThrowsMessage<InvalidArgument>(HasSubstr("increase strictly")));
  EXPECT_THROW(pos.push_imu({2000, Eigen::Vector3d(std::nan(""), 0, 0), Eigen::Vector3d::Zero()}), InvalidArgument);
  PositionerSettings bad;
  bad.c = 0;
  EXPECT_THROW(Positioner4D(bad, 200.0), InvalidArgument);
  bad = PositionerSettings{};
  bad.cov_block = 0;
  EXPECT_THROW(Positioner4D(bad, 200.0), InvalidArgument);
}

TEST(Positioner4D, StopsAreDetectedAndZeroVelocityApplied) {
  const Recording rec = short_walk(5, 60.0);
  const Trajectory4D t = run_positioning(rec, PositionerSettings{});
  std::size_t true_rest_flagged = 0;
  std::size_t moving_flagged = 0;
  for (std::size_t i = 0; i < t.poses.size(); ++i) {
    const bool truly_still = rec.truth[i].v_world->norm() < 1e-9;
    if (t.poses[i].flags & kFlagZupt) {
      if (truly_still) ++true_rest_flagged;
      if (rec.truth[i].v_world->norm() > 0.05) ++moving_flagged;
    }
  }
  EXPECT_GT(true_rest_flagged, 50u);
  EXPECT_EQ(moving_flagged, 0u);
}

TEST(Positioner4D, CovarianceStepsEndAtRestTransitions) {
  // A step ends after cov_block samples or at the sample where the rest decision flips, so no
  // stop waits more than one step for its first zero-velocity update (this walk's updates all
  // pass the gate).
  const Recording rec = short_walk(5, 60.0);
  const PositionerSettings settings;
  const Trajectory4D t = run_positioning(rec, settings);
  ASSERT_EQ(t.stats.zupt_rejected, 0u);
  std::size_t stops = 0;
  for (std::size_t i = 1; i + 40 < t.poses.size(); ++i) {
    const bool enter = (t.poses[i].flags & kFlagAtRest) && !(t.poses[i - 1].flags & kFlagAtRest) &&
                       !(t.poses[i].flags & kFlagAlignment);
    if (!enter) continue;
    std::size_t run = 0;
    while (i + run < t.poses.size() && (t.poses[i + run].flags & kFlagAtRest)) ++run;
    if (run < static_cast<std::size_t>(2 * settings.cov_block)) continue;
    ++stops;
    std::size_t first_zupt = 0;
    while (!(t.poses[i + first_zupt].flags & kFlagZupt)) ++first_zupt;
    // The step holding sample i ends there: it is all rest only if it is sample i alone (the
    // previous step ended at i - 1); otherwise the next step, i + 1 ... i + cov_block, is.
    const auto cb = static_cast<std::size_t>(settings.cov_block);
    EXPECT_TRUE(first_zupt == 0 || first_zupt == cb) << "stop at sample " << i << ": " << first_zupt;
  }
  EXPECT_GE(stops, 3u);
}

TEST(Positioner4D, WalkAccuracyCausalAndSmoothed) {
  // Walking pace (1.1-1.5 m/s) needs c above the paper's 1 m/s.
  sim::WalkSettings w;
  w.seed = 2;
  w.cruise_min_mps = 1.1;
  w.cruise_max_mps = 1.5;
  const Recording rec = sim::simulate_walk(w);
  PositionerSettings s;
  s.c = spacetime::kSpeedOfLightSI;
  const auto gt = truth_of(rec);
  const auto causal =
      eval::evaluate(gt, io::to_stamped(run_positioning(rec, s).poses), eval::Alignment::kSe3, 1.0, 0.001);
  const auto smooth =
      eval::evaluate(gt, io::to_stamped(run_positioning(rec, s, true).poses), eval::Alignment::kSe3, 1.0, 0.001);
  // docs/benchmarks.md: 30 seeds average 0.34 % causal, 0.12 % smoothed.
  EXPECT_LT(causal.ate_percent_of_distance(), 0.6);
  EXPECT_LT(smooth.ate_percent_of_distance(), 0.3);
  EXPECT_LT(smooth.ate_m.rmse, causal.ate_m.rmse);
}

TEST(Positioner4D, AhrsModeKeepsTranslationZero) {
  const Recording rec = short_walk(4, 20.0);
  PositionerSettings s;
  s.mode = EstimatorMode::kAhrs;
  const Trajectory4D t = run_positioning(rec, s);
  for (const auto& p : t.poses) ASSERT_EQ(p.p, Eigen::Vector3d::Zero());
  const auto& g = rec.truth.back().q_world_body;
  EXPECT_LT(Eigen::AngleAxisd(t.poses.back().q_world_body * g.conjugate()).angle(), 0.05);
}

// A 10-minute gap in the IMU stream (the samples after 20 s shifted by 600 s, the truth with
// them): integrated across, dead reckoning runs away; with max_gap_s the velocity is reset at the
// gap, the run says so, and the walk after it stays near the truth.
TEST(Positioner4D, LongGapIsNotIntegratedAcross) {
  Recording rec = short_walk(5, 40.0);
  const std::int64_t cut = rec.imu.front().t_ns + 20'000'000'000LL;
  constexpr std::int64_t kGap = 600'000'000'000LL;
  for (auto& x : rec.imu) x.t_ns += x.t_ns > cut ? kGap : 0;
  for (auto& x : rec.truth) x.t_ns += x.t_ns > cut ? kGap : 0;
  for (auto& x : rec.mag) x.t_ns += x.t_ns > cut ? kGap : 0;
  PositionerSettings s;
  s.c = spacetime::kSpeedOfLightSI;
  const auto top_speed = [](const Trajectory4D& t) {
    double v = 0.0;
    for (const auto& p : t.poses) v = std::max(v, p.v.norm());
    return v;
  };
  const auto end_error = [&](const Trajectory4D& t) { return (t.poses.back().p - rec.truth.back().p_world).norm(); };
  PositionerSettings across = s;
  across.max_gap_s = std::numeric_limits<double>::infinity();
  const Trajectory4D runaway = run_positioning(rec, across);
  EXPECT_EQ(runaway.stats.gaps_reset, 0u);
  EXPECT_GT(end_error(runaway), 1000.0);
  const Trajectory4D t = run_positioning(rec, s);
  EXPECT_EQ(t.stats.gaps_reset, 1u);
  EXPECT_NEAR(t.stats.longest_gap_reset_s, 600.0, 0.1);
  EXPECT_LT(top_speed(t), 3.0);
  EXPECT_LT(end_error(t), 10.0);
  const Trajectory4D smoothed = run_positioning(rec, s, true);
  EXPECT_LT(top_speed(smoothed), 3.0);
  EXPECT_LT(end_error(smoothed), 10.0);
  PositionerSettings bad = s;
  bad.max_gap_s = std::nan("");
  EXPECT_THROW(run_positioning(rec, bad), InvalidArgument);
}

// A recording that starts in the middle of a walk: the alignment window is not at rest, and the
// run says so (a start at rest says nothing).
TEST(Positioner4D, StartInMotionIsWarnedAbout) {
  Recording rec = short_walk(3, 40.0);
  EXPECT_TRUE(run_positioning(rec, PositionerSettings{}).stats.warnings.empty());
  // The first time the walker is 1 m from the start, plus a second: well into the walk.
  const auto moving = std::find_if(rec.truth.begin(), rec.truth.end(), [&](const TruthSample& g) {
    return (g.p_world - rec.truth.front().p_world).norm() > 1.0;
  });
  ASSERT_NE(moving, rec.truth.end());
  const std::int64_t t0 = moving->t_ns + 1'000'000'000LL;
  std::erase_if(rec.imu, [&](const ImuSample& x) { return x.t_ns < t0; });
  std::erase_if(rec.mag, [&](const MagSample& x) { return x.t_ns < t0; });
  std::erase_if(rec.truth, [&](const TruthSample& x) { return x.t_ns < t0; });
  PositionerSettings si;
  si.c = spacetime::kSpeedOfLightSI;  // the drift of such a start runs past the paper's c = 1 m/s
  const Trajectory4D t = run_positioning(rec, si);
  EXPECT_FALSE(t.stats.align_stationary);
  ASSERT_EQ(t.stats.warnings.size(), 1u);
  EXPECT_THAT(t.stats.warnings[0], HasSubstr("does not start at rest"));
}

}  // namespace
}  // namespace nav4d::imu
