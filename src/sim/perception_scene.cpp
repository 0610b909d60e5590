/// @file
/// @brief The built-in perception scene.
#include "nav4d/sim/perception_scene.hpp"

#include <cmath>

namespace nav4d::sim {

std::optional<Eigen::Vector3d> PerceptionScene::moving_velocity(std::uint16_t object_id) const {
  // Ids: 0 the room, 1.. the boxes, then the spheres.
  if (object_id == 0) return std::nullopt;
  const std::size_t k = object_id - 1u;
  const Eigen::Vector3d v = k < scene.boxes.size() ? scene.boxes[k].velocity
                            : k - scene.boxes.size() < scene.spheres.size()
                                ? scene.spheres[k - scene.boxes.size()].velocity
                                : Eigen::Vector3d::Zero();
  if (v.isZero()) return std::nullopt;
  return t_world_scene.linear() * v;
}

PerceptionScene perception_scene(const Eigen::Vector3d& start_p_world, const Eigen::Quaterniond& start_q_world_body) {
  PerceptionScene s;
  const Eigen::Vector3d fwd0 = start_q_world_body * Eigen::Vector3d::UnitX();
  const double heading0 = std::atan2(fwd0.y(), fwd0.x());
  s.t_world_scene.linear() = Eigen::AngleAxisd(heading0, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  s.t_world_scene.translation() = start_p_world - Eigen::Vector3d(0, 0, 1.5);
  s.scene.room_min = {-6, -6, 0};
  s.scene.room_max = {8, 6, 3};
  s.scene.boxes.push_back({{3.0, 2.2, 0.0}, {3.8, 3.0, 1.0}, Eigen::Vector3d::Zero(), 31});
  s.scene.boxes.push_back({{4.5, -3.2, 0.0}, {5.3, -2.4, 1.6}, Eigen::Vector3d::Zero(), 32});
  s.scene.spheres.push_back({{4.0, -2.4, 1.3}, 0.45, {0.0, 0.8, 0.0}, 41});
  s.scene.spheres.push_back({{3.2, 1.8, 0.7}, 0.4, {0.15, -0.55, 0.0}, 42});
  s.rig = StereoRigModel{}.resized(480, 360);  // f = 315 px
  s.rig.baseline_m = 0.2;
  s.rig.supersample = 1;
  s.t_body_cam.linear() << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  s.t_body_cam.translation() = Eigen::Vector3d(0.1, 0, 0);
  return s;
}

}  // namespace nav4d::sim
