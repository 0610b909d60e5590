/// @file
/// @brief A simulated road drive with GNSS: a car at 8-22 m/s on gentle curves and hills (body x
/// forward, y left, z up; no side slip), its IMU, u-blox-like fixes (noise, a set latency, an
/// antenna lever arm, outages) and CAN speed, with the exact truth. Deterministic per seed; the
/// test fixture of the GNSS fusion (docs/gnss.md).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "nav4d/core/geodetic.hpp"
#include "nav4d/imu/imu_types.hpp"

namespace nav4d::sim {

struct DriveSettings {
  std::uint64_t seed = 1;
  double duration_s = 60.0;
  double imu_rate_hz = 100.0;
  imu::ImuNoise noise;  ///< EuRoC ADIS16448 by default
  double gyro_bias_sigma = 0.002;
  double accel_bias_sigma = 0.02;
  Geodetic datum{37.7210, -122.4723, 31.6};  ///< where the drive starts
  double fix_rate_hz = 10.0;
  double fix_sigma_h_m = 0.5;  ///< white noise per horizontal axis
  double fix_sigma_v_m = 1.0;
  double fix_latency_s = 0.1;     ///< arrival - measurement
  bool fix_sigma_in_log = false;  ///< write the sigmas into the fixes (a receiver that reports them)
  Eigen::Vector3d lever_arm_m = Eigen::Vector3d::Zero();  ///< antenna in the body frame
  double speed_rate_hz = 50.0;
  double speed_sigma_mps = 0.05;
  double speed_scale = 1.0;  ///< CAN speed = true speed / scale
  void validate() const;
};

/// The drive: IMU, truth (ENU at the datum, with velocity), GNSS fixes (log time = epoch +
/// latency; speed and course of the antenna), CAN speed, rec.datum.
[[nodiscard]] imu::Recording simulate_drive(const DriveSettings& settings);

}  // namespace nav4d::sim
