/// @file
/// @brief Pose4D helpers: interpolation, trajectory figures, reference trajectories, the start
/// window.
#include <gtest/gtest.h>

#include "nav4d/core/error.hpp"
#include "nav4d/imu/pose4d.hpp"
#include "nav4d/imu/stationary_detector.hpp"

namespace nav4d::imu {
namespace {

std::vector<Pose4D> two_poses() {
  std::vector<Pose4D> tr(2);
  tr[0].t_ns = 0;
  tr[1].t_ns = 1'000'000'000;
  tr[1].p = Eigen::Vector3d(2, 0, 0);
  tr[1].q_world_body = Eigen::Quaterniond(Eigen::AngleAxisd(1.0, Eigen::Vector3d::UnitZ()));
  tr[1].v = Eigen::Vector3d(1, 0, 0);
  return tr;
}

TEST(PoseAt, InterpolatesBetweenPosesAndRefusesOutside) {
  const auto tr = two_poses();
  const auto p = pose_at(tr, 500'000'000);
  EXPECT_TRUE(p.t_world_sensor.translation().isApprox(Eigen::Vector3d(1, 0, 0)));
  EXPECT_NEAR(Eigen::AngleAxisd(p.t_world_sensor.linear()).angle(), 0.5, 1e-12);
  EXPECT_TRUE(p.v_world.isApprox(Eigen::Vector3d(0.5, 0, 0)));
  EXPECT_THROW((void)pose_at(tr, 2'000'000'000), InvalidArgument);
  EXPECT_THROW((void)pose_at(tr, -1), InvalidArgument);
  EXPECT_THROW((void)pose_at({}, 0), InvalidArgument);
}

TEST(PoseAt, ASensorOnTheBodyIsComposedOnTheRight) {
  const auto tr = two_poses();
  Eigen::Isometry3d t_bs = Eigen::Isometry3d::Identity();
  t_bs.translation() = Eigen::Vector3d(0, 1, 0);  // 1 m to the body's left
  const auto p = pose_at(tr, 1'000'000'000, t_bs);
  // At the end the body is turned 1 rad about z: the sensor sits at p + R (0, 1, 0).
  const Eigen::Vector3d expect =
      Eigen::Vector3d(2, 0, 0) + Eigen::AngleAxisd(1.0, Eigen::Vector3d::UnitZ()) * Eigen::Vector3d(0, 1, 0);
  EXPECT_TRUE(p.t_world_sensor.translation().isApprox(expect, 1e-12));
}

TEST(TrajectoryFigures, DistanceTopSpeedAndGammaRange) {
  std::vector<Pose4D> tr(3);
  for (int i = 0; i < 3; ++i) tr[static_cast<std::size_t>(i)].t_ns = i * 500'000'000LL;
  tr[1].p = Eigen::Vector3d(3, 4, 0);  // 5 m
  tr[2].p = Eigen::Vector3d(3, 4, 1);  // 1 m
  tr[1].speed = 0.7;
  tr[1].gamma = 1.4;
  tr[2].speed = 0.2;
  tr[2].gamma = 1.02;
  const TrajectoryFigures f = figures_of(tr);
  EXPECT_DOUBLE_EQ(f.duration_s, 1.0);
  EXPECT_DOUBLE_EQ(f.distance_m, 6.0);
  EXPECT_DOUBLE_EQ(f.top_speed_mps, 0.7);
  EXPECT_DOUBLE_EQ(f.top_speed_t_s, 0.5);
  EXPECT_DOUBLE_EQ(f.gamma_min, 1.0);
  EXPECT_DOUBLE_EQ(f.gamma_max, 1.4);
  const TrajectoryFigures none = figures_of({});
  EXPECT_EQ(none.distance_m, 0.0);
  EXPECT_EQ(none.gamma_max, 1.0);
}

TEST(ReferenceTrajectory, AGeographicTruthIsExpressedInTheOutputFrameAndMasksAreKept) {
  Recording rec;
  rec.truth.resize(3);
  rec.truth[0].p_world = Eigen::Vector3d(1, 2, 3);  // ENU: 1 east, 2 north, 3 up
  rec.truth[1].position_valid = false;
  rec.truth[2].scored = false;
  rec.truth_frame = WorldFrame::kEnu;
  const ReferenceTrajectory ned = reference_trajectory(rec, WorldFrame::kNed);
  ASSERT_EQ(ned.all.size(), 3u);
  EXPECT_TRUE(ned.all[0].p.isApprox(Eigen::Vector3d(2, 1, -3)));
  EXPECT_EQ(ned.complete.size(), 2u);  // sample 1 has no position
  EXPECT_EQ(ned.scored, (std::vector<bool>{true, true, false}));
  // A truth in the reference system's own frame is used as it is.
  rec.truth_frame = std::nullopt;
  EXPECT_TRUE(reference_trajectory(rec, WorldFrame::kNed).all[0].p.isApprox(Eigen::Vector3d(1, 2, 3)));
}

TEST(StartWindow, SteadyAtRestAndASteadyTurn) {
  std::vector<ImuSample> imu(300);
  for (std::size_t i = 0; i < imu.size(); ++i) {
    imu[i].t_ns = static_cast<std::int64_t>(i) * 5'000'000;  // 200 Hz
    imu[i].accel_mps2 = Eigen::Vector3d(0, 0, 9.81);
  }
  const StartWindow rest = start_window(imu, 1.0);
  EXPECT_EQ(rest.samples, 201u);  // up to and including the first sample 1 s after the first
  EXPECT_TRUE(rest.steady(9.81));
  EXPECT_TRUE(rest.at_rest(9.81));
  for (auto& s : imu) s.gyro_radps = Eigen::Vector3d(0, 0, 0.5);  // a steady turn
  const StartWindow turn = start_window(imu, 1.0);
  EXPECT_TRUE(turn.steady(9.81));
  EXPECT_FALSE(turn.at_rest(9.81));
  for (std::size_t i = 0; i < imu.size(); i += 2) imu[i].accel_mps2.x() = 2.0;  // shaking
  EXPECT_FALSE(start_window(imu, 1.0).steady(9.81));
  EXPECT_NEAR(start_window(imu).accel_std, std::sqrt(1.0 * 300.0 / 299.0 / 3.0), 1e-9);
}

}  // namespace
}  // namespace nav4d::imu
