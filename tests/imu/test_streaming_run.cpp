/// @file
/// @brief Runs chunk by chunk: the walk generated in chunks is the walk; a streaming run gives the
/// batch run's poses; the windowed smoother is the one-pass smoother while the history fits a
/// window and stays close to it beyond; the figures and the decimated copy of a trajectory.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "nav4d/core/error.hpp"
#include "nav4d/eval/trajectory_metrics.hpp"
#include "nav4d/imu/positioner4d.hpp"
#include "nav4d/imu/recording_source.hpp"
#include "nav4d/imu/trajectory_digest.hpp"
#include "nav4d/sim/walk_simulator.hpp"

namespace nav4d::imu {
namespace {

sim::WalkSettings walk(double duration_s, std::uint64_t seed = 3) {
  sim::WalkSettings w;
  w.seed = seed;
  w.duration_s = duration_s;
  return w;
}

void expect_same_pose(const Pose4D& a, const Pose4D& b, std::size_t i) {
  ASSERT_EQ(a.t_ns, b.t_ns) << "pose " << i;
  ASSERT_EQ(a.p, b.p) << "pose " << i;
  ASSERT_EQ(a.v, b.v) << "pose " << i;
  ASSERT_EQ(a.q_world_body.coeffs(), b.q_world_body.coeffs()) << "pose " << i;
  ASSERT_EQ(a.zeta_temporal, b.zeta_temporal) << "pose " << i;
  ASSERT_EQ(a.flags, b.flags) << "pose " << i;
}

TEST(WalkSource, ChunksAreTheWholeWalk) {
  const Recording whole = sim::simulate_walk(walk(30.0));
  for (const double chunk_s : {0.001, 0.73, 5.0, 29.999, 1e9}) {
    sim::WalkSource source(walk(30.0), chunk_s);
    Recording chunk;
    std::size_t imu = 0, mag = 0, chunks = 0;
    while (source.next(chunk)) {
      ++chunks;
      ASSERT_FALSE(chunk.imu.empty());
      ASSERT_EQ(chunk.truth.size(), chunk.imu.size());
      for (std::size_t k = 0; k < chunk.imu.size(); ++k, ++imu) {
        ASSERT_LT(imu, whole.imu.size());
        ASSERT_EQ(chunk.imu[k].t_ns, whole.imu[imu].t_ns) << "chunk " << chunk_s << " s, sample " << imu;
        ASSERT_EQ(chunk.imu[k].accel_mps2, whole.imu[imu].accel_mps2);
        ASSERT_EQ(chunk.imu[k].gyro_radps, whole.imu[imu].gyro_radps);
        ASSERT_EQ(chunk.truth[k].p_world, whole.truth[imu].p_world);
      }
      for (const auto& m : chunk.mag) {
        ASSERT_EQ(m.t_ns, whole.mag[mag].t_ns);
        ASSERT_EQ(m.field_ut, whole.mag[mag].field_ut);
        ++mag;
      }
    }
    EXPECT_EQ(imu, whole.imu.size()) << chunk_s;
    EXPECT_EQ(mag, whole.mag.size()) << chunk_s;
    EXPECT_GE(chunks, 1u);
    EXPECT_DOUBLE_EQ(source.progress(), 1.0);
    EXPECT_EQ(source.info().source, whole.source);
  }
}

TEST(PeekedSource, GivesTheHeadItReadFirstThenTheRest) {
  const Recording whole = sim::simulate_walk(walk(10.0));
  PeekedSource peeked(std::make_unique<sim::WalkSource>(walk(10.0), 0.73));
  Recording chunk;
  std::size_t imu = 0, chunks = 0;
  while (peeked.next(chunk)) {
    ++chunks;
    for (const auto& s : chunk.imu) ASSERT_EQ(s.t_ns, whole.imu[imu++].t_ns);
  }
  EXPECT_EQ(imu, whole.imu.size());
  EXPECT_GE(chunks, 13u);
  EXPECT_FALSE(peeked.next(chunk));
  EXPECT_DOUBLE_EQ(peeked.progress(), 1.0);
  // A source that fails on its first chunk fails at construction.
  struct Failing final : RecordingSource {
    Recording info_;
    bool next(Recording&) override { throw IoError("unreadable"); }
    [[nodiscard]] const Recording& info() const override { return info_; }
  };
  EXPECT_THROW(PeekedSource(std::make_unique<Failing>()), IoError);
}

TEST(ReadAheadSource, GivesTheInnerChunksInOrderAndThrowsAtTheChunkThatFailed) {
  const Recording whole = sim::simulate_walk(walk(10.0));
  ReadAheadSource ahead(std::make_unique<sim::WalkSource>(walk(10.0), 0.73));
  EXPECT_EQ(ahead.info().source, whole.source);  // the description from the start
  Recording chunk;
  std::size_t imu = 0, chunks = 0;
  while (ahead.next(chunk)) {
    ++chunks;
    ASSERT_EQ(chunk.truth.size(), chunk.imu.size());
    for (const auto& s : chunk.imu) {
      ASSERT_EQ(s.t_ns, whole.imu[imu].t_ns);
      ASSERT_EQ(s.accel_mps2, whole.imu[imu].accel_mps2);
      ++imu;
    }
  }
  EXPECT_EQ(imu, whole.imu.size());
  EXPECT_GE(chunks, 13u);
  EXPECT_FALSE(ahead.next(chunk));
  EXPECT_TRUE(chunk.imu.empty());
  EXPECT_DOUBLE_EQ(ahead.progress(), 1.0);
  // Two good chunks, then a failure: the failure comes with the third next(), not before, and
  // the repairs counted up to the last chunk handed over are in info().
  struct FailsThird final : RecordingSource {
    Recording info_;
    int calls = 0;
    bool next(Recording& c) override {
      if (++calls == 3) throw ParseError("log.csv", 42, "t", "not a number");
      c.imu.assign(1, ImuSample{static_cast<std::int64_t>(calls), Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()});
      info_.repairs.junk_rows_skipped = static_cast<std::size_t>(calls);
      return true;
    }
    [[nodiscard]] const Recording& info() const override { return info_; }
  };
  ReadAheadSource failing(std::make_unique<FailsThird>());
  ASSERT_TRUE(failing.next(chunk));
  EXPECT_EQ(chunk.imu.front().t_ns, 1);
  EXPECT_EQ(failing.info().repairs.junk_rows_skipped, 1u);
  ASSERT_TRUE(failing.next(chunk));
  EXPECT_EQ(chunk.imu.front().t_ns, 2);
  EXPECT_THROW((void)failing.next(chunk), ParseError);
  EXPECT_FALSE(failing.next(chunk));  // and nothing after it
  // Left with a chunk being read: the destructor waits for it.
  ReadAheadSource left(std::make_unique<sim::WalkSource>(walk(10.0), 0.73));
}

TEST(StreamingRun, GivesTheBatchRunsPoses) {
  const Recording whole = sim::simulate_walk(walk(60.0));
  PositionerSettings s;
  const Trajectory4D batch = run_positioning(whole, s);
  sim::WalkSource source(walk(60.0), 7.3);
  std::vector<Pose4D> streamed;
  std::size_t truth = 0;
  StreamSinks sinks;
  sinks.chunk = [&](const Recording& c) { truth += c.truth.size(); };
  sinks.poses = [&](const std::vector<Pose4D>& p) { streamed.insert(streamed.end(), p.begin(), p.end()); };
  const StreamRun run = run_positioning(source, s, false, sinks);
  ASSERT_EQ(streamed.size(), batch.poses.size());
  for (std::size_t i = 0; i < streamed.size(); ++i) expect_same_pose(streamed[i], batch.poses[i], i);
  EXPECT_EQ(run.imu_samples, whole.imu.size());
  EXPECT_EQ(run.mag_samples, whole.mag.size());
  EXPECT_EQ(truth, whole.truth.size());
  EXPECT_EQ(run.poses, batch.poses.size());
  EXPECT_EQ(run.stats.zupt_updates, batch.stats.zupt_updates);
  EXPECT_EQ(run.stats.mag_used, batch.stats.mag_used);
}

TEST(StreamingRun, SmoothsAsOnePassWhileTheHistoryFitsAWindow) {
  const Recording whole = sim::simulate_walk(walk(60.0));
  PositionerSettings s;
  const Trajectory4D batch = run_positioning(whole, s, true);
  sim::WalkSource source(walk(60.0), 11.0);
  std::vector<Pose4D> streamed;
  StreamSinks sinks;
  sinks.poses = [&](const std::vector<Pose4D>& p) { streamed.insert(streamed.end(), p.begin(), p.end()); };
  const StreamRun run = run_positioning(source, s, true, sinks);  // 60 s: 1500 steps, one window
  EXPECT_TRUE(run.smoothed);
  EXPECT_EQ(run.smoothing_windows, 1u);
  ASSERT_EQ(streamed.size(), batch.poses.size());
  for (std::size_t i = 0; i < streamed.size(); ++i) expect_same_pose(streamed[i], batch.poses[i], i);
}

TEST(StreamingRun, WindowedSmoothingStaysCloseToOnePass) {
  // 300 s at 200 Hz, cov_block 8: 7500 steps in windows of 1000 seeing the default overlap (1024) more.
  const Recording whole = sim::simulate_walk(walk(300.0, 11));
  PositionerSettings s;
  const Trajectory4D one_pass = run_positioning(whole, s, true);
  const Trajectory4D forward = run_positioning(whole, s, false);
  MemorySource source(whole);
  std::vector<Pose4D> windowed;
  StreamSinks sinks;
  sinks.poses = [&](const std::vector<Pose4D>& p) { windowed.insert(windowed.end(), p.begin(), p.end()); };
  const StreamRun run =
      run_positioning(source, s, true, sinks, {}, StreamSmoothing{1000, StreamSmoothing{}.overlap_steps});
  EXPECT_GE(run.smoothing_windows, 7u);
  ASSERT_EQ(windowed.size(), one_pass.poses.size());
  double worst = 0.0, worst_forward = 0.0;
  for (std::size_t i = 0; i < windowed.size(); ++i) {
    ASSERT_EQ(windowed[i].t_ns, one_pass.poses[i].t_ns);
    worst = std::max(worst, (windowed[i].p - one_pass.poses[i].p).norm());
    worst_forward = std::max(worst_forward, (forward.poses[i].p - one_pass.poses[i].p).norm());
  }
  // The windowed smoother is far closer to the one-pass smoother than the filter is (seen: 10 cm at
  // most, at the ends of windows, the samples with the least of their future in the pass).
  EXPECT_LT(worst, 0.1 * worst_forward) << "windowed " << worst << " m, forward " << worst_forward << " m";
  EXPECT_LT(worst, 0.15);
}

TEST(StreamingRun, RefusesARecordingOfOneSample) {
  Recording one;
  one.source = "one.csv";
  one.imu.push_back({});
  MemorySource source(one);
  EXPECT_THROW((void)run_positioning(source, PositionerSettings{}, false, StreamSinks{}), InvalidArgument);
}

TEST(TrajectoryDigest, FiguresAccumulateAsFiguresOf) {
  const Trajectory4D t = run_positioning(sim::simulate_walk(walk(30.0)), PositionerSettings{});
  FiguresAccumulator acc;
  for (const auto& p : t.poses) acc.add(p);
  const TrajectoryFigures a = acc.figures();
  const TrajectoryFigures b = figures_of(t.poses);
  EXPECT_EQ(a.duration_s, b.duration_s);
  EXPECT_EQ(a.distance_m, b.distance_m);
  EXPECT_EQ(a.top_speed_mps, b.top_speed_mps);
  EXPECT_EQ(a.top_speed_t_s, b.top_speed_t_s);
  EXPECT_EQ(a.gamma_max, b.gamma_max);
  EXPECT_GT(b.distance_m, 1.0);
}

TEST(TrajectoryDigest, DecimatorKeepsShortTrajectoriesWholeAndBoundsLongOnes) {
  std::vector<Pose4D> poses(10000);
  for (std::size_t i = 0; i < poses.size(); ++i) {
    poses[i].t_ns = static_cast<std::int64_t>(i) * 5'000'000;
    const double t = static_cast<double>(i) * 0.005;
    poses[i].p = {std::sin(t), std::cos(0.3 * t), 0.01 * t};
    poses[i].speed = 1.0 + 0.1 * std::sin(t);
  }
  poses[4321].speed = 50.0;  // a spike between strides
  poses[777].p.z() = -3.0;
  poses[5555].flags = kFlagSuperluminal;
  TrajectoryDecimator whole(10000);
  for (const auto& p : poses) whole.add(p);
  ASSERT_EQ(whole.poses().size(), poses.size());
  EXPECT_EQ(whole.stride(), 1u);

  TrajectoryDecimator small(100);
  for (const auto& p : poses) small.add(p);
  const auto kept = small.poses();
  EXPECT_LE(kept.size(), 100u + 64u + 9u);
  EXPECT_GE(kept.size(), 50u);
  EXPECT_TRUE(
      std::is_sorted(kept.begin(), kept.end(), [](const Pose4D& a, const Pose4D& b) { return a.t_ns < b.t_ns; }));
  EXPECT_TRUE(std::adjacent_find(kept.begin(), kept.end(),
                                 [](const Pose4D& a, const Pose4D& b) { return a.t_ns == b.t_ns; }) == kept.end());
  const auto has = [&](std::size_t i) {
    return std::any_of(kept.begin(), kept.end(), [&](const Pose4D& p) { return p.t_ns == poses[i].t_ns; });
  };
  EXPECT_TRUE(has(0));
  EXPECT_TRUE(has(poses.size() - 1));
  EXPECT_TRUE(has(4321)) << "the top speed";
  EXPECT_TRUE(has(777)) << "the lowest z";
  EXPECT_TRUE(has(5555)) << "a clamped sample";
  EXPECT_THROW(TrajectoryDecimator(3), InvalidArgument);
}

}  // namespace
}  // namespace nav4d::imu
