/// @file
/// @brief World-frame conventions: ENU (default), NED, NWU.
#pragma once

#include <Eigen/Core>
#include <string>
#include <string_view>

#include "nav4d/core/enum_names.hpp"

namespace nav4d {

/// Axis convention of the world frame. x, y, z name the directions of the world axes.
enum class WorldFrame { kEnu, kNed, kNwu };
inline constexpr EnumNames<WorldFrame, 3> kWorldFrameNames{
    {{WorldFrame::kEnu, "enu"}, {WorldFrame::kNed, "ned"}, {WorldFrame::kNwu, "nwu"}}};

/// Parses "enu", "ned" or "nwu" (case-insensitive); throws InvalidArgument otherwise.
[[nodiscard]] WorldFrame parse_world_frame(std::string_view text);
[[nodiscard]] std::string to_string(WorldFrame frame);

/// Gravity acceleration in the world frame (m/s^2): (0,0,-g) for ENU and NWU, (0,0,+g) for NED.
[[nodiscard]] Eigen::Vector3d gravity_world(WorldFrame frame, double g = 9.80665);

/// Rotation R_frame_enu mapping ENU coordinates to `frame` coordinates.
[[nodiscard]] Eigen::Matrix3d rotation_from_enu(WorldFrame frame);

}  // namespace nav4d
