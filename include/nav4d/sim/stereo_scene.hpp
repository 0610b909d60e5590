/// @file
/// @brief A textured 3-D scene (a room of planes, boxes and spheres, optionally moving) rendered
/// by ray casting into rectified stereo pairs with exact ground truth: depth, disparity and the
/// id of the object each pixel sees. The texture is a function of the 3-D surface point, so both
/// views of a point agree exactly. Deterministic; the fixtures of nav4d's stereo and perception
/// tests and the built-in default's depth.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

#include "nav4d/stereo/stereo_io.hpp"

namespace nav4d::sim {

/// A sphere that moves linearly: centre(t) = centre + velocity * t.
struct SceneSphere {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  double radius = 0.5;
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();  ///< m/s, world frame
  std::uint32_t texture_seed = 1;
};

/// An axis-aligned box that moves linearly.
struct SceneBox {
  Eigen::Vector3d min = Eigen::Vector3d::Zero();
  Eigen::Vector3d max = Eigen::Vector3d::Ones();
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();
  std::uint32_t texture_seed = 2;
};

/// Static world: the inside of an axis-aligned room (floor, ceiling, four walls) plus objects.
struct StereoScene {
  Eigen::Vector3d room_min{-6.0, -6.0, 0.0};
  Eigen::Vector3d room_max{6.0, 6.0, 3.0};
  std::vector<SceneBox> boxes;
  std::vector<SceneSphere> spheres;
  double texture_scale_m = 0.08;  ///< size of the finest texture features on surfaces
  /// The built-in scene: a room with three boxes and two spheres, all static.
  [[nodiscard]] static StereoScene default_scene();
};

/// Pinhole stereo rig: rectified, the right camera `baseline_m` along the left camera's +x.
struct StereoRigModel {
  int width = 640;
  int height = 480;
  double f = 420.0;  ///< focal length, px
  double cx = 319.5;
  double cy = 239.5;
  double baseline_m = 0.11;
  double noise_sigma = 1.0;  ///< image noise, grey levels (0 = none)
  int supersample = 2;       ///< samples per pixel along each axis (anti-aliasing)
  void validate() const;
  /// The same rig with images of width x height: the same horizontal field of view (f scaled
  /// with the width), the principal point at the new centre.
  [[nodiscard]] StereoRigModel resized(int new_width, int new_height) const;
  /// The rig's calibration as the matcher takes it (no principal-point offset between the views).
  [[nodiscard]] stereo::StereoCalib calib() const { return {f, cx, cy, 0.0, baseline_m, 0}; }
};

/// One rendered pair with exact truth for the left view.
struct RenderedPair {
  cv::Mat left, right;  ///< CV_8U grey
  cv::Mat depth;        ///< CV_32F, metres along the left camera's optical axis (+inf: none)
  cv::Mat disparity;    ///< CV_32F, f * baseline / depth
  cv::Mat object_id;    ///< CV_16U: 0 room, 1.. boxes, then spheres
};

/// Renders the scene at time t (objects moved to t) from the left camera pose T_world_camera
/// (camera frame: x right, y down, z forward). `seed` drives the image noise.
[[nodiscard]] RenderedPair render_stereo(const StereoScene& scene, const StereoRigModel& rig,
                                         const Eigen::Isometry3d& T_world_camera, double t = 0.0,
                                         std::uint64_t seed = 1);

/// The built-in default's depth: the default scene seen by the default rig from (-2, -0.3, 1.4)
/// towards (3, 0.3, 0.9).
[[nodiscard]] RenderedPair default_stereo_view();

/// A camera pose looking from `eye` towards `target` with the world +z up in the image.
[[nodiscard]] Eigen::Isometry3d look_at(const Eigen::Vector3d& eye, const Eigen::Vector3d& target);

}  // namespace nav4d::sim
