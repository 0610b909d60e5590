/// @file
/// @brief Pedestrian dead reckoning for a hand-held phone (docs/indoor.md): attitude from nav4d's
/// own AHRS, steps from the accelerometer, Weinberg step lengths, heading of the walking direction,
/// and the magnetic field in gravity-aligned components.
#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "nav4d/imu/positioner4d.hpp"
#include "nav4d/io/indoor_io.hpp"

namespace nav4d::indoor {

struct StepSettings {
  double lowpass_hz = 3.0;      ///< low-pass of the specific-force norm before peak finding, Hz
  double min_peak_mps2 = 0.6;   ///< a step's peak above g, m/s^2
  double min_interval_s = 0.3;  ///< shortest time between two steps, s
  double max_interval_s = 1.6;  ///< a longer gap ends a walking bout (the step length is not stretched over it), s
  void validate() const;
};

/// One detected step: its time (the peak), the specific-force swing over it, and the mean
/// direction of travel over it in the AHRS's world frame (ENU yaw, from east towards north).
struct Step {
  std::int64_t t_ns = 0;
  double amplitude_mps2 = 0;  ///< max - min of the low-passed |f| between the previous step and this one
  double yaw_rad = 0;         ///< heading of the phone's +y axis (the walking direction held flat in front)
  /// The field averaged over the step, gravity-aligned: magnitude, horizontal, vertical (up), uT.
  Eigen::Vector3d field_ut = Eigen::Vector3d::Zero();
};

/// Weinberg's model: length = k * amplitude^(1/4).
[[nodiscard]] double step_length(double amplitude_mps2, double k);
inline constexpr double kDefaultWeinbergK = 0.47;  ///< a documented default (docs/indoor.md) when no map calibrates it

/// A walk prepared for PDR and mapping: the attitude at every IMU sample, the steps, and the field
/// in gravity-aligned components at every magnetometer sample.
struct PreparedWalk {
  io::IndoorTrace trace;
  std::vector<imu::Pose4D> attitude;  ///< nav4d's AHRS (orientation only) at the IMU stamps
  imu::PositionerStats attitude_stats;
  std::vector<Step> steps;
  std::vector<std::int64_t> field_t_ns;
  std::vector<Eigen::Vector3d> field_ut;  ///< (|b|, horizontal, vertical up) per magnetometer sample
};

/// Runs the AHRS (settings.mode is forced to kAhrs), finds the steps and the field components.
[[nodiscard]] PreparedWalk prepare_walk(io::IndoorTrace trace, const imu::PositionerSettings& settings,
                                        const StepSettings& steps = {});

/// The waypoint path position at t (linear in time between waypoints) and the distance in time to
/// the nearer waypoint, s; nullopt outside [first, last] waypoint.
struct WaypointPosition {
  Eigen::Vector2d p;
  double gap_s;   ///< time to the nearer waypoint, s
  double span_s;  ///< the length of the waypoint interval, s
};
[[nodiscard]] std::optional<WaypointPosition> waypoint_position(const std::vector<io::Waypoint>& w, std::int64_t t_ns);

/// Dead reckoning on the floor: per step, position += length * (cos, sin)(yaw + heading_offset),
/// from `start` at `t0_ns`. Returns the position after each step (index as `walk.steps`).
[[nodiscard]] std::vector<Eigen::Vector2d> dead_reckon(const PreparedWalk& walk, Eigen::Vector2d start,
                                                       double heading_offset_rad, double weinberg_k);

/// The position at t on a stepped track (linear between steps; before the first step: start).
[[nodiscard]] Eigen::Vector2d track_at(const std::vector<Step>& steps, const std::vector<Eigen::Vector2d>& track,
                                       Eigen::Vector2d start, std::int64_t t_ns);

}  // namespace nav4d::indoor
