/// @file
/// @brief World-frame conventions.
#include "nav4d/core/frames.hpp"

#include "nav4d/core/error.hpp"
#include "nav4d/core/parse.hpp"

namespace nav4d {

WorldFrame parse_world_frame(std::string_view text) {
  const std::string t = to_lower(trim(text));
  if (t == "enu") return WorldFrame::kEnu;
  if (t == "ned") return WorldFrame::kNed;
  if (t == "nwu") return WorldFrame::kNwu;
  throw InvalidArgument("world frame '" + std::string(text) + "' must be one of enu, ned, nwu");
}

std::string to_string(WorldFrame frame) {
  switch (frame) {
    case WorldFrame::kEnu: return "enu";
    case WorldFrame::kNed: return "ned";
    case WorldFrame::kNwu: return "nwu";
  }
  return "enu";
}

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
