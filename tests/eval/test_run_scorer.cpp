/// @file
/// @brief Scores taken as a run goes: all of it below the limit (score_run's figures exactly), a
/// time grid above it (figures of the grid's poses, close to the full ones; memory bounded).
#include "nav4d/eval/run_scorer.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "nav4d/core/error.hpp"

namespace nav4d::eval {
namespace {

/// A wandering reference at 200 Hz and an estimate with a drifting error, their stamps offset by
/// 1 ms (association within 3 ms).
struct Pair {
  ReferenceTrajectory ref;
  StampedTrajectory est;
};

Pair make_pair(std::size_t n) {
  Pair out;
  std::mt19937_64 rng(5);
  std::normal_distribution<double> g(0.0, 0.01);
  Eigen::Vector3d drift = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < n; ++i) {
    const double t = static_cast<double>(i) * 0.005;
    const std::int64_t t_ns = 1'000'000'000LL + static_cast<std::int64_t>(i) * 5'000'000LL;
    const Eigen::Vector3d p(3.0 * std::sin(0.05 * t), 2.0 * std::cos(0.031 * t), 0.2 * std::sin(0.2 * t));
    const Eigen::Quaterniond q(Eigen::AngleAxisd(0.1 * t, Eigen::Vector3d::UnitZ()));
    out.ref.all.push_back({t_ns, p, q});
    out.ref.scored.push_back(true);
    out.ref.complete.push_back({t_ns, p, q});
    drift += Eigen::Vector3d(g(rng), g(rng), 0.1 * g(rng)) * 0.05;
    out.est.push_back({t_ns + 1'000'000, p + drift, q});
  }
  return out;
}

/// Feeds the reference in chunks ahead of the estimate, as a run does.
RunScorer feed(const Pair& pr, std::size_t max_poses) {
  RunScorer s(max_poses);
  const std::size_t chunk = 1000;
  std::size_t e = 0;
  for (std::size_t i = 0; i < pr.ref.all.size(); i += chunk) {
    ReferenceTrajectory c;
    for (std::size_t k = i; k < std::min(i + chunk, pr.ref.all.size()); ++k) {
      c.all.push_back(pr.ref.all[k]);
      c.scored.push_back(pr.ref.scored[k]);
      c.complete.push_back(pr.ref.complete[k]);
    }
    s.add_reference(c);
    for (; e + 2 * chunk < i + chunk && e < pr.est.size(); ++e) s.add_estimate(pr.est[e]);  // the estimate lags
  }
  for (; e < pr.est.size(); ++e) s.add_estimate(pr.est[e]);
  return s;
}

TEST(RunScorer, BelowTheLimitIsScoreRunExactly) {
  const Pair pr = make_pair(20000);
  const RunScorer s = feed(pr, 20000);
  EXPECT_EQ(s.grid_s(), 0.0);
  const RunAccuracy a = s.score(true);
  const RunAccuracy b = score_run(pr.ref, pr.est, true);
  ASSERT_TRUE(a.se3 && b.se3);
  EXPECT_EQ(a.se3->ate_m.rmse, b.se3->ate_m.rmse);
  EXPECT_EQ(a.se3->rpe_trans_m.median, b.se3->rpe_trans_m.median);
  EXPECT_EQ(a.se3->matched, b.se3->matched);
  ASSERT_TRUE(a.orientation && b.orientation);
  EXPECT_EQ(a.orientation->total_deg.rmse, b.orientation->total_deg.rmse);
  ASSERT_TRUE(a.drift && b.drift);
  EXPECT_EQ(a.drift->end_drift_percent, b.drift->end_drift_percent);
}

TEST(RunScorer, AboveTheLimitScoresATimeGridCloseToTheWhole) {
  const Pair pr = make_pair(100000);  // 500 s
  const RunScorer s = feed(pr, 4096);
  // 500 s in at most 4096 poses: the grid step is 1/512 s doubled to >= 0.122 s, i.e. 0.125 s.
  EXPECT_DOUBLE_EQ(s.grid_s(), 0.125);
  EXPECT_LE(s.estimate_kept(), 4096u);
  EXPECT_LE(s.reference_kept(), 6u * 4096u) << "the reference is kept near the grid only";
  const RunAccuracy a = s.score(true);
  const RunAccuracy b = score_run(pr.ref, pr.est, true);
  ASSERT_TRUE(a.se3 && b.se3);
  EXPECT_NEAR(a.se3->ate_m.rmse, b.se3->ate_m.rmse, 0.02 * b.se3->ate_m.rmse);
  EXPECT_NEAR(a.se3->ate_m.median, b.se3->ate_m.median, 0.05 * b.se3->ate_m.median);
  EXPECT_GT(a.se3->matched, 3900u);
  // RPE over 1 s: the grid divides the second, so the pairs are 1 s apart as in the whole.
  EXPECT_NEAR(a.se3->rpe_trans_m.rmse, b.se3->rpe_trans_m.rmse, 0.1 * b.se3->rpe_trans_m.rmse);
  ASSERT_TRUE(a.orientation);
  EXPECT_GT(a.orientation->total_deg.count, 3900u);
  EXPECT_NEAR(a.se3->gt_length_m, b.se3->gt_length_m, 0.01 * b.se3->gt_length_m);
}

TEST(RunScorer, RefusesATinyLimit) { EXPECT_THROW(RunScorer(3), InvalidArgument); }

}  // namespace
}  // namespace nav4d::eval
