/// @file
/// @brief A timestamped SE(3) pose, the common currency of trajectory files and metrics.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <vector>

namespace nav4d {

/// Pose of a body in a world frame at t_ns: q maps body vectors to world vectors.
struct StampedPose {
  std::int64_t t_ns = 0;
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
};

using StampedTrajectory = std::vector<StampedPose>;

/// A reference (ground-truth) trajectory as the metrics use it.
struct ReferenceTrajectory {
  StampedTrajectory all;       ///< every sample
  std::vector<bool> scored;    ///< per sample of `all`: orientation valid and inside the protocol's mask
  StampedTrajectory complete;  ///< the samples with a valid position and orientation
};

}  // namespace nav4d
