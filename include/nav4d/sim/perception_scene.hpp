/// @file
/// @brief The built-in perception scene: a room with two static boxes and two moving spheres,
/// placed at the start of a walk and seen by a stereo rig looking forward from the body.
#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <optional>

#include "nav4d/sim/stereo_scene.hpp"

namespace nav4d::sim {

struct PerceptionScene {
  StereoScene scene;  ///< in the scene frame
  StereoRigModel rig;
  Eigen::Isometry3d t_body_cam = Eigen::Isometry3d::Identity();     ///< the camera on the body
  Eigen::Isometry3d t_world_scene = Eigen::Isometry3d::Identity();  ///< the scene in the walk's world
  /// The world velocity of the object with this id (RenderedPair::object_id) if it moves;
  /// nullopt for the room and static objects.
  [[nodiscard]] std::optional<Eigen::Vector3d> moving_velocity(std::uint16_t object_id) const;
  /// The pair the rig sees from the camera pose `t_world_cam` (in the walk's world) at `t_s`
  /// seconds after the walk's start (the spheres moved to then); `seed` drives the image noise.
  [[nodiscard]] RenderedPair render(const Eigen::Isometry3d& t_world_cam, double t_s, std::uint64_t seed) const {
    return render_stereo(scene, rig, t_world_scene.inverse() * t_world_cam, t_s, seed);
  }
};

/// The scene in a frame attached to a walk's start: origin 1.5 m below the start position, x
/// along the initial heading; a 480 x 360 rig (f = 315 px, baseline 0.2 m) 10 cm ahead of the
/// body looking along its x axis (z_cam = x_body, x_cam = -y_body, y_cam = -z_body).
[[nodiscard]] PerceptionScene perception_scene(const Eigen::Vector3d& start_p_world,
                                               const Eigen::Quaterniond& start_q_world_body);

}  // namespace nav4d::sim
