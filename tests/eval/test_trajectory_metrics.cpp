/// @file
/// @brief Umeyama alignment, ATE, RPE and orientation errors against closed forms.
#include "nav4d/eval/trajectory_metrics.hpp"

#include <gtest/gtest.h>

#include <random>

#include "nav4d/core/error.hpp"

namespace nav4d::eval {
namespace {

StampedTrajectory helix(int n) {
  StampedTrajectory t;
  for (int i = 0; i < n; ++i) {
    const double s = 0.1 * i;
    t.push_back({static_cast<std::int64_t>(i) * 100'000'000, Eigen::Vector3d(std::cos(s), std::sin(s), 0.1 * s),
                 Eigen::Quaterniond(Eigen::AngleAxisd(s, Eigen::Vector3d::UnitZ()))});
  }
  return t;
}

TEST(Umeyama, RecoversKnownSimilarity) {
  const auto gt = helix(50);
  const Eigen::Matrix3d r = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  const Eigen::Vector3d t(1, -2, 0.5);
  const double s = 1.7;
  Eigen::Matrix3Xd est(3, 50);
  Eigen::Matrix3Xd g(3, 50);
  for (int i = 0; i < 50; ++i) {
    g.col(i) = gt[static_cast<std::size_t>(i)].p;
    est.col(i) = r.transpose() * (g.col(i) - t) / s;  // gt = s R est + t
  }
  const auto sim = umeyama(est, g, true);
  EXPECT_LT((sim.r - r).norm(), 1e-9);
  EXPECT_LT((sim.t - t).norm(), 1e-9);
  EXPECT_NEAR(sim.s, s, 1e-9);
  const Eigen::Matrix3Xd two_est = est.leftCols(2);
  const Eigen::Matrix3Xd two_gt = g.leftCols(2);
  bool threw = false;
  try {
    (void)umeyama(two_est, two_gt, false);
  } catch (const InvalidArgument&) {
    threw = true;
  }
  EXPECT_TRUE(threw) << "two points cannot fix an alignment";
}

TEST(Evaluate, IdenticalIsZeroAndOffsetIsMeasured) {
  const auto gt = helix(100);
  const auto e0 = evaluate(gt, gt, Alignment::kSe3);
  EXPECT_LT(e0.ate_m.rmse, 1e-9);
  EXPECT_LT(e0.rpe_trans_m.rmse, 1e-9);
  auto shifted = gt;
  for (auto& p : shifted) p.p += Eigen::Vector3d(0.3, 0, 0);
  EXPECT_NEAR(evaluate(gt, shifted, Alignment::kNone).ate_m.rmse, 0.3, 1e-12);
  EXPECT_LT(evaluate(gt, shifted, Alignment::kSe3).ate_m.rmse, 1e-9);
  // RPE ignores a constant offset even without alignment.
  EXPECT_LT(evaluate(gt, shifted, Alignment::kNone).rpe_trans_m.rmse, 1e-9);
  // A uniformly scaled estimate: Sim3 removes it, SE3 does not.
  auto scaled = gt;
  for (auto& p : scaled) p.p *= 2.0;
  EXPECT_LT(evaluate(gt, scaled, Alignment::kSim3).ate_m.rmse, 1e-9);
  EXPECT_GT(evaluate(gt, scaled, Alignment::kSe3).ate_m.rmse, 0.1);
}

TEST(Evaluate, PositionYawAlignmentRemovesAYawAndOffsetButNotATilt) {
  const auto gt = helix(200);
  const Eigen::Quaterniond yaw(Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitZ()));
  const Eigen::Quaterniond tilt(Eigen::AngleAxisd(0.05, Eigen::Vector3d::UnitX()));
  auto yawed = gt, tilted = gt;
  for (auto& p : yawed) {
    p.p = yaw * p.p + Eigen::Vector3d(1, -2, 0.5);
    p.q = yaw * p.q;
  }
  for (auto& p : tilted) p.p = tilt * p.p;
  EXPECT_LT(evaluate(gt, yawed, Alignment::kPosYaw).ate_m.rmse, 1e-9);
  EXPECT_GT(evaluate(gt, tilted, Alignment::kPosYaw).ate_m.rmse, 1e-3);  // a tilt is an error
  EXPECT_LT(evaluate(gt, tilted, Alignment::kSe3).ate_m.rmse, 1e-9);
  EXPECT_EQ(parse_alignment("4dof"), Alignment::kPosYaw);
  EXPECT_EQ(to_string(Alignment::kPosYaw), "posyaw");
}

TEST(DriftErrors, ZeroForTheTruthAndTheScaleErrorForAScaledEstimate) {
  const auto gt = helix(300);
  const auto d0 = drift_errors(gt, gt, {1.0, 5.0});
  ASSERT_EQ(d0.rpe_percent.size(), 2U);
  EXPECT_LT(d0.rpe_percent[0].second.max, 1e-9);
  EXPECT_LT(d0.end_drift_percent, 1e-9);
  EXPECT_GT(d0.rpe_percent[1].second.count, 200U);
  // Along a straight line every displacement 1 % too long: 1 % on every segment and at the end.
  StampedTrajectory line, longer;
  for (int i = 0; i < 300; ++i) {
    const Eigen::Quaterniond q(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()));
    line.push_back({static_cast<std::int64_t>(i) * 100'000'000, Eigen::Vector3d(0.1 * i, 0.05 * i, 0), q});
    longer.push_back({line.back().t_ns, 1.01 * line.back().p, q});
  }
  const auto d1 = drift_errors(line, longer, {1.0, 5.0});
  EXPECT_NEAR(d1.rpe_percent[0].second.median, 1.0, 1e-9);
  EXPECT_NEAR(d1.rpe_percent[1].second.max, 1.0, 1e-9);
  EXPECT_NEAR(d1.end_drift_percent, 1.0, 1e-9);
  EXPECT_THROW((void)drift_errors(gt, gt, {0.0}), InvalidArgument);
}

TEST(ErrorStats, MedianMinMaxOfOddAndEvenCounts) {
  const ErrorStats odd = stats_of({5, 1, 4, 2, 3});
  EXPECT_EQ(odd.median, 3);
  EXPECT_EQ(odd.min, 1);
  EXPECT_EQ(odd.max, 5);
  const ErrorStats even = stats_of({7, 1, 3, 10});
  EXPECT_EQ(even.median, 5);
  EXPECT_EQ(even.min, 1);
  EXPECT_EQ(even.max, 10);
  EXPECT_DOUBLE_EQ(even.mean, 5.25);
  EXPECT_EQ(stats_of({}).count, 0u);
}

TEST(Evaluate, NeedsMatchingStamps) {
  const auto gt = helix(10);
  auto other = gt;
  for (auto& p : other) p.t_ns += 1'000'000'000'000LL;
  EXPECT_THROW((void)evaluate(gt, other, Alignment::kSe3), InvalidArgument);
}

TEST(OrientationErrors, SplitsHeadingAndInclination) {
  const auto gt = helix(20);
  std::vector<bool> scored(gt.size(), true);
  auto yawed = gt;
  for (auto& p : yawed) p.q = Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitZ()) * p.q;
  const auto e = orientation_errors(gt, scored, yawed);
  EXPECT_NEAR(e.total_deg.rmse, 0.1 * 180 / M_PI, 1e-6);
  EXPECT_NEAR(e.heading_deg.rmse, 0.1 * 180 / M_PI, 1e-6);
  EXPECT_LT(e.inclination_deg.rmse, 1e-6);
  auto tilted = gt;
  for (auto& p : tilted) p.q = Eigen::AngleAxisd(0.05, Eigen::Vector3d::UnitX()) * p.q;
  const auto f = orientation_errors(gt, scored, tilted);
  EXPECT_NEAR(f.inclination_deg.rmse, 0.05 * 180 / M_PI, 1e-6);
  EXPECT_LT(f.heading_deg.rmse, 1e-6);
  std::vector<bool> none(gt.size(), false);
  EXPECT_THROW((void)orientation_errors(gt, none, tilted), InvalidArgument);
}

TEST(OrientationErrors, AHeadingWithoutAbsoluteReferenceIsScoredAfterItsConstantOffset) {
  // A world yawed by 170 deg (an estimate whose yaw is its first camera's), heading errors of
  // +-0.02 rad about it and a tilt of 0.03 rad: the offset comes out as 170 deg (a circular mean:
  // the errors straddle +-180), the heading RMSE as 0.02 rad, the inclination as before.
  const auto gt = helix(40);
  std::vector<bool> scored(gt.size(), true);
  auto est = gt;
  for (std::size_t i = 0; i < est.size(); ++i) {
    const double wobble = i % 2 == 0 ? 0.02 : -0.02;
    est[i].q = Eigen::AngleAxisd(170.0 * M_PI / 180 + wobble, Eigen::Vector3d::UnitZ()) *
               Eigen::AngleAxisd(0.03, Eigen::Vector3d::UnitX()) * est[i].q;
  }
  const auto raw = orientation_errors(gt, scored, est);
  EXPECT_GT(raw.heading_deg.rmse, 160.0);
  EXPECT_FALSE(raw.heading_offset_deg.has_value());
  const auto e = orientation_errors(gt, scored, est, 0.002, true);
  ASSERT_TRUE(e.heading_offset_deg.has_value());
  EXPECT_NEAR(*e.heading_offset_deg, 170.0, 1e-6);
  EXPECT_NEAR(e.heading_deg.rmse, 0.02 * 180 / M_PI, 1e-3);
  EXPECT_NEAR(e.inclination_deg.rmse, 0.03 * 180 / M_PI, 1e-3);
}

}  // namespace
}  // namespace nav4d::eval
