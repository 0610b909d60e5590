/// @file
/// @brief Real public data against thresholds (skipped where ../shared/data is absent). The
/// figures printed here are the ones docs/benchmarks.md reports.
#include <gtest/gtest.h>

#include <cstdio>

#include "nav4d/eval/trajectory_metrics.hpp"
#include "nav4d/imu/positioner4d.hpp"
#include "nav4d/io/recording_io.hpp"
#include "nav4d/io/trajectory_io.hpp"
#include "nav4d/jobs/jobs.hpp"
#include "support/data_dir.hpp"

namespace nav4d {
namespace {

eval::OrientationErrors broad_errors(const std::string& trial, imu::EstimatorMode mode = imu::EstimatorMode::kAhrs) {
  const auto rec = io::read_recording(test::dataset("broad/data_hdf5/" + trial + ".hdf5"));
  imu::PositionerSettings s;
  s.mode = mode;
  s.c = 299792458.0;
  const auto t = imu::run_positioning(rec, s);
  StampedTrajectory gt;
  std::vector<bool> scored;
  for (const auto& g : rec.truth) {
    gt.push_back({g.t_ns, g.p_world, g.q_world_body});
    scored.push_back(g.scored && g.orientation_valid);
  }
  const auto e = eval::orientation_errors(gt, scored, io::to_stamped(t.poses), 0.002);
  std::printf("BROAD %s (%s): total %.2f deg, heading %.2f deg, inclination %.2f deg (%zu samples)\n", trial.c_str(),
              mode == imu::EstimatorMode::kAhrs ? "ahrs" : "ins", e.total_deg.rmse, e.heading_deg.rmse,
              e.inclination_deg.rmse, e.total_deg.count);
  return e;
}

// Goal: at or below VQF (9D, online, defaults) under the published protocol: 1.80 and 2.57 deg.
TEST(RealBroad, Trial10OrientationAtOrBelowVqf) {
  NAV4D_REQUIRE_DATASET(test::dataset("broad/data_hdf5/10_undisturbed_slow_translation_A.hdf5"));
  EXPECT_LE(broad_errors("10_undisturbed_slow_translation_A").total_deg.rmse, 1.80);
}

TEST(RealBroad, Trial30OrientationAtOrBelowVqf) {
  NAV4D_REQUIRE_DATASET(test::dataset("broad/data_hdf5/30_disturbed_stationary_magnet_C.hdf5"));
  EXPECT_LE(broad_errors("30_disturbed_stationary_magnet_C").total_deg.rmse, 2.57);
}

// Sustained fast translation: the accelerometer's world-frame low-pass keeps every sample (leaving
// out the large ones biased it: 62 deg in AHRS mode before).
TEST(RealBroad, Trial18FastTranslationHoldsTheInclinationInBothModes) {
  const std::string t = "18_undisturbed_fast_translation_with_breaks_B";
  NAV4D_REQUIRE_DATASET(test::dataset("broad/data_hdf5/" + t + ".hdf5"));
  EXPECT_LE(broad_errors(t, imu::EstimatorMode::kAhrs).inclination_deg.rmse, 1.5);  // 0.95 measured
  EXPECT_LE(broad_errors(t, imu::EstimatorMode::kIns).inclination_deg.rmse, 1.5);   // 1.01 measured
}

// Minutes of motion without a stop: the INS's attitude falls back to the accelerometer once its
// velocity has been unaided for 15 s, so the velocity error does not drag it along (3.96 and 4.70
// deg before, AHRS 1.21 and 1.36).
TEST(RealBroad, InsWithoutStopsIsNotWorseThanAhrsByMuch) {
  for (const std::string t : {"02_undisturbed_slow_rotation_B", "11_undisturbed_slow_translation_B"}) {
    NAV4D_REQUIRE_DATASET(test::dataset("broad/data_hdf5/" + t + ".hdf5"));
    const double ahrs = broad_errors(t, imu::EstimatorMode::kAhrs).total_deg.rmse;
    EXPECT_LE(broad_errors(t, imu::EstimatorMode::kIns).total_deg.rmse, ahrs + 0.2) << t;
  }
}

TEST(RealEuroc, V102PureInertialFromGroundTruthState) {
  const auto dir = test::dataset("euroc-v1-02-imu-window/real_data");
  NAV4D_REQUIRE_DATASET(dir);
  auto rec = io::read_recording(dir);
  const auto& g0 = rec.truth.front();
  std::erase_if(rec.imu, [&](const imu::ImuSample& s) { return s.t_ns < g0.t_ns; });
  imu::PositionerSettings s;
  s.c = spacetime::kSpeedOfLightSI;  // a MAV flies faster than the paper's 1 m/s
  s.zupt = false;
  s.use_mag = false;
  s.align_s = 0.001;
  imu::NavState x0;
  x0.p = g0.p_world;
  x0.v = *g0.v_world;
  x0.q = g0.q_world_body;
  x0.bg = *g0.gyro_bias;
  x0.ba = *g0.accel_bias;
  s.initial_state = x0;
  const auto t = imu::run_positioning(rec, s);
  // Measured 0.57, 1.65 and 7.8 m (docs/benchmarks.md); the limits leave room, not slack.
  const double limits[] = {1.0, 3.0, 15.0};
  int k = 0;
  for (double after : {5.0, 10.0, 20.0}) {
    const auto t_ns = g0.t_ns + static_cast<std::int64_t>(after * 1e9);
    const auto est = std::lower_bound(t.poses.begin(), t.poses.end(), t_ns,
                                      [](const imu::Pose4D& p, std::int64_t v) { return p.t_ns < v; });
    const auto gt = std::lower_bound(rec.truth.begin(), rec.truth.end(), t_ns,
                                     [](const imu::TruthSample& p, std::int64_t v) { return p.t_ns < v; });
    ASSERT_NE(est, t.poses.end());
    ASSERT_NE(gt, rec.truth.end());
    const double err = (est->p - gt->p_world).norm();
    std::printf("EuRoC V1_02 pure inertial from the ground-truth state: %.0f s -> %.3f m\n", after, err);
    EXPECT_LT(err, limits[k++]);
  }
}

TEST(RealXio, StairsClimbIsPlausible) {
  const auto p =
      test::dataset("xio-gait-tracking/Gait Tracking With x-IMU/Datasets/stairsAndCorridor_CalInertialAndMag.csv");
  NAV4D_REQUIRE_DATASET(p);
  io::ReadOptions o;
  o.rate_hz = 256.0;
  const auto rec = io::read_recording(p, o);
  imu::PositionerSettings s = imu::foot_mounted_settings();
  s.c = spacetime::kSpeedOfLightSI;  // a foot swings faster than 1 m/s
  const auto t = imu::run_positioning(rec, s);
  double zmax = -1e9;
  double zmin = 1e9;
  for (const auto& q : t.poses) {
    zmax = std::max(zmax, q.p.z());
    zmin = std::min(zmin, q.p.z());
  }
  const double climb = t.poses.back().p.z() - t.poses.front().p.z();
  std::printf("x-io stairs and corridor: net climb %.2f m, z range %.2f m, rest share %.2f\n", climb, zmax - zmin,
              static_cast<double>(t.stats.rest_samples) / static_cast<double>(t.poses.size()));
  EXPECT_GT(t.stats.zupt_updates, 100u);  // foot stances are detected
  // One storey of stairs, then a level corridor: about 3 m up, ending near the top.
  EXPECT_GT(climb, 2.0);
  EXPECT_LT(climb, 4.0);
  EXPECT_LT(zmax - zmin, 4.5);
}

/// GPS as the world reference on the comma2k19 drive (u-blox fixes, phone IMU, CAN speed) against
/// comma's fused pose, in the local ENU frame without alignment (docs/gnss.md; the goals:
/// median 0.40 m, p95 0.70 m, vertical 1.0 m, roll and pitch 0.5 deg, yaw 1 deg).
TEST(RealComma2k19, GnssInsAgainstThePose) {
  const auto rec = test::dataset("comma2k19-example");
  NAV4D_REQUIRE_DATASET(rec);
  jobs::RunOptions o;
  o.recording = rec;
  o.out_dir = std::filesystem::temp_directory_path() / "nav4d_RealComma2k19";
  o.settings.c = 299792458.0;
  o.report = false;
  const jobs::RunResult r = jobs::run(o);
  ASSERT_TRUE(r.summary.gnss.has_value());
  const auto& g = *r.summary.gnss;
  std::printf(
      "comma2k19: horizontal median %.3f m, p95 %.3f m, vertical median %.3f m, roll %.2f pitch %.2f yaw %.2f "
      "deg, latency %.3f s (%s)\n",
      *g.horizontal_median_m, *g.horizontal_p95_m, *g.vertical_median_m, *g.roll_median_deg, *g.pitch_median_deg,
      *g.yaw_median_deg, g.latency_s, g.latency_source.c_str());
  EXPECT_LT(*g.horizontal_median_m, 0.45);
  EXPECT_LT(*g.horizontal_p95_m, 0.70);
  EXPECT_LT(*g.vertical_median_m, 1.3);
  EXPECT_LT(*g.roll_median_deg, 0.5);
  EXPECT_LT(*g.pitch_median_deg, 0.5);
  EXPECT_LT(*g.yaw_median_deg, 1.0);
  EXPECT_NEAR(g.latency_s, 0.08, 0.03);  // the position's delay against the pose (docs/gnss.md)
  // The datum is the first fix; the pose's first position lies within metres of it.
  EXPECT_NEAR(g.datum_lat_lon_h[0], 37.7210, 1e-3);
}

}  // namespace
}  // namespace nav4d
