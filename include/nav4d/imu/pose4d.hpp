/// @file
/// @brief The positioner's output sample (`Pose4D`: navigation state and its 4D quantities) and
/// the pose of a trajectory at any time between its samples.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <optional>
#include <vector>

#include "nav4d/core/frames.hpp"
#include "nav4d/core/stamped_pose.hpp"
#include "nav4d/imu/imu_types.hpp"
#include "nav4d/spacetime/metric.hpp"
#include "nav4d/spacetime/rotation4.hpp"
#include "nav4d/spacetime/spacetime_pose.hpp"

namespace nav4d::imu {

/// One output sample: navigation state plus its 4D quantities, world frame of the settings.
struct Pose4D {
  std::int64_t t_ns = 0;
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  Eigen::Vector3d v = Eigen::Vector3d::Zero();
  Eigen::Quaterniond q_world_body = Eigen::Quaterniond::Identity();
  double speed = 0.0;          ///< |v|, m/s
  double gamma = 1.0;          ///< Lorentz factor of the previous step's velocity (Eq. 4)
  double tau = 1.0;            ///< tau_Gamma under the chosen reading
  double t_zeta = 0.0;         ///< temporal translation of this step, Eq. (8), m
  double zeta = 0.0;           ///< c (t - t0), m
  double zeta_temporal = 0.0;  ///< running sum of t_zeta, m
  spacetime::Angles6 angles;   ///< psi, theta, phi and the shifted angles (Eq. 11)
  std::uint32_t flags = 0;
  double rest_statistic = 0.0;
  /// The four-vector chi = (zeta, x, y, z) (Eq. 2).
  [[nodiscard]] spacetime::FourVector chi() const { return {zeta, p.x(), p.y(), p.z()}; }
  /// The 10-DoF pose (R_6 | T_4), T_4 = chi (Eq. 3).
  [[nodiscard]] spacetime::SpacetimePose pose() const { return {chi(), angles}; }
};

/// A trajectory's pose at a time between its samples.
struct PoseAt {
  Eigen::Isometry3d t_world_sensor;  ///< world <- sensor (the body when no sensor is given)
  Eigen::Vector3d v_world;           ///< the body's velocity
};

/// The pose at t_ns of a sensor rigidly mounted on the body (T_body_sensor; identity: the body),
/// from a trajectory with increasing stamps: linear in position and velocity, slerp in rotation
/// between the samples around t_ns. Throws InvalidArgument outside [first, last] stamp.
[[nodiscard]] PoseAt pose_at(const std::vector<Pose4D>& trajectory, std::int64_t t_ns,
                             const Eigen::Isometry3d& t_body_sensor = Eigen::Isometry3d::Identity());

/// Ground truth as a trajectory (position, orientation, velocity where known, else zero), e.g. for
/// pose_at; the 4D fields keep their defaults.
[[nodiscard]] std::vector<Pose4D> poses_of(const std::vector<TruthSample>& truth);

/// The figures of a trajectory summary.json reports.
struct TrajectoryFigures {
  double duration_s = 0.0;     ///< last minus first stamp (0 for fewer than 2 poses)
  double distance_m = 0.0;     ///< sum of the steps' lengths
  double top_speed_mps = 0.0;  ///< the largest |v|
  double top_speed_t_s = 0.0;  ///< when, from the first stamp
  double gamma_min = 1.0;      ///< the Lorentz factor's range
  double gamma_max = 1.0;
};
[[nodiscard]] TrajectoryFigures figures_of(const std::vector<Pose4D>& trajectory);

/// A recording's ground truth as the metrics use it, in world frame `frame` when the truth's own
/// frame is known (Recording::truth_frame), as it is otherwise.
[[nodiscard]] ReferenceTrajectory reference_trajectory(const Recording& rec, WorldFrame frame);
/// The same for truth samples whose world frame is `truth_frame` (a chunk of a recording).
[[nodiscard]] ReferenceTrajectory reference_trajectory(const std::vector<TruthSample>& truth,
                                                       std::optional<WorldFrame> truth_frame, WorldFrame frame);

}  // namespace nav4d::imu
