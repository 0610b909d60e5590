/// @file
/// @brief World-frame conventions.
#include "nav4d/core/frames.hpp"

#include "nav4d/core/error.hpp"
#include "nav4d/core/parse.hpp"

namespace nav4d {

WorldFrame parse_world_frame(std::string_view text) {
  if (const auto f = value_of(kWorldFrameNames, to_lower(trim(text)))) return *f;
  throw InvalidArgument("world frame '" + std::string(text) + "' must be one of enu, ned, nwu");
}

std::string to_string(WorldFrame frame) { return std::string(name_of(kWorldFrameNames, frame)); }

Eigen::Vector3d gravity_world(WorldFrame frame, double g) {
  return frame == WorldFrame::kNed ? Eigen::Vector3d(0, 0, g) : Eigen::Vector3d(0, 0, -g);
}

Eigen::Matrix3d rotation_from_enu(WorldFrame frame) {
  Eigen::Matrix3d r;
  switch (frame) {
    case WorldFrame::kEnu: r.setIdentity(); break;
    // NED: north = ENU y, east = ENU x, down = -ENU z.
    case WorldFrame::kNed: r << 0, 1, 0, 1, 0, 0, 0, 0, -1; break;
    // NWU: north = ENU y, west = -ENU x, up = ENU z.
    case WorldFrame::kNwu: r << 0, 1, 0, -1, 0, 0, 0, 0, 1; break;
  }
  return r;
}

}  // namespace nav4d
