/// @file
/// @brief The time parameterisation of a lattice schedule. Private to the planning module.
#pragma once
#include <Eigen/Core>
#include <vector>

#include "nav4d/planning/planner.hpp"

namespace nav4d::planning::detail {

/// Executes the lattice schedule with bounded speed and acceleration: a tracker with velocity
/// feed-forward; ends at rest at the goal.
std::vector<TrajectorySample> track(const std::vector<Eigen::Vector3d>& ref, const Robot& robot,
                                    const Eigen::Vector2d& v0, double sample_dt, double& arrival);

}  // namespace nav4d::planning::detail
