/// @file
/// @brief Motions that never stop, as a hand-held camera rig or a small drone moves: a smooth
/// closed-form path (a slow circle through a room plus random sinusoids; 0.3-1.5 m/s, yaw rates
/// up to 60 deg/s) with its exact IMU readings (EuRoC ADIS16448 noise and bias walk), ground truth
/// per IMU sample, and the stereo camera that rides on the body, rendered from the room scene.
/// Deterministic per seed. Where visual-inertial positioning is tested at length.
#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <string>

#include "nav4d/core/enum_names.hpp"
#include "nav4d/imu/imu_types.hpp"
#include "nav4d/sim/stereo_scene.hpp"
#include "nav4d/stereo/stereo_sequence.hpp"

namespace nav4d::sim {

enum class MotionKind {
  kHandheld,  ///< carried at chest height: small height changes, hand tremor in roll and pitch
  kDrone,     ///< flying: larger height changes, roll and pitch from the horizontal acceleration
};
inline constexpr EnumNames<MotionKind, 2> kMotionKindNames{
    {{MotionKind::kHandheld, "handheld"}, {MotionKind::kDrone, "drone"}}};
[[nodiscard]] MotionKind parse_motion_kind(const std::string& text);  ///< "handheld" or "drone"
[[nodiscard]] std::string to_string(MotionKind kind);

struct MotionSettings {
  std::uint64_t seed = 1;
  MotionKind kind = MotionKind::kHandheld;
  double duration_s = 120.0;
  double imu_rate_hz = 200.0;
  double camera_rate_hz = 20.0;
  double max_speed_mps = 1.5;         ///< the path is scaled down until its top speed is within this
  double max_yaw_rate_radps = 1.047;  ///< 60 deg/s
  imu::ImuNoise noise;                ///< EuRoC ADIS16448 by default
  double gyro_bias_sigma = 0.002;
  double accel_bias_sigma = 0.01;
  /// The camera's clock against the IMU's: t_imu = t_camera + offset (a frame taken at IMU time
  /// t is stamped t - offset), as `nav4d run --camera-offset` reads it.
  double camera_time_offset_s = 0.0;
  void validate() const;
};

/// The simulated recording (format "simulated", truth with velocity and biases per IMU sample;
/// no magnetometer: indoors it would not be the reference).
[[nodiscard]] imu::Recording simulate_motion(const MotionSettings& settings);

/// Where the stereo camera sits on the simulated body (x forward, y left, z up): looking forward,
/// 5 cm ahead of the IMU.
[[nodiscard]] Eigen::Isometry3d motion_body_camera();

/// The room the motions move through: 12 x 12 x 3 m, textured, boxes and spheres along the walls
/// (the path keeps 1.5 m from every object).
[[nodiscard]] StereoScene motion_scene();

/// The rig the motions carry: 376 x 240 px, 78 deg horizontal field of view, 11 cm baseline.
[[nodiscard]] StereoRigModel motion_rig();

/// The stereo camera of a simulated motion as a sequence: frames at the motion's camera rate on
/// the IMU's grid, rendered (render_stereo of motion_scene) from the recording's true body poses
/// with motion_body_camera and motion_rig. `rec` must outlive the sequence.
[[nodiscard]] stereo::StereoSequence motion_stereo_sequence(const imu::Recording& rec, const MotionSettings& motion);

}  // namespace nav4d::sim
