/// @file
/// @brief Visual fixed points as a reference for the inertial filter: landmarks triangulated from
/// the rectified stereo pair, kept in the world frame, and their reprojections in later frames
/// used as measurement updates of the error-state filter (left and right pixel of each tracked
/// corner, Jacobians with respect to position, velocity and attitude), chi-square gated.
/// docs/vio.md gives the design and its approximations.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <optional>
#include <string>
#include <unordered_map>
#include <vector>

#include "nav4d/imu/ins_filter.hpp"
#include "nav4d/stereo/stereo_io.hpp"
#include "nav4d/vio/stereo_tracker.hpp"

namespace nav4d::vio {

struct VisualUpdateSettings {
  double pixel_sigma = 1.0;               ///< corner position noise, px (each of u_left, v, u_right)
  double gate_chi2 = 11.34;               ///< per-corner innovation gate (3 dof, 99 %)
  double min_depth_m = 0.3;               ///< landmarks nearer than this are not made
  double max_depth_m = 25.0;              ///< nor farther (their depth is too uncertain)
  double init_velocity_sigma_mps = 1.5;   ///< velocity prior where the filter knows less (cold start)
  double anchor_position_sigma_m = 1e-3;  ///< the first frame defines the map: position sigma there
  int ungated_frames = 2;                 ///< frames after anchoring whose corners are not gated
  int max_corners_per_update = 150;
  /// Refine a landmark with its first stereo sightings (information-weighted), up to this many.
  int refine_sightings = 3;
  void validate() const;
};

/// A visual fixed point.
struct Landmark {
  std::uint64_t id = 0;
  Eigen::Vector3d p_world = Eigen::Vector3d::Zero();
  Eigen::Matrix3d cov = Eigen::Matrix3d::Identity();  ///< m^2, from the stereo geometry
  std::int64_t first_t_ns = 0, last_t_ns = 0;
  int sightings = 1;  ///< frames that saw it
  int used = 0;       ///< updates it took part in
  /// How p_world moves per second of camera-clock offset (the velocity of the camera's view of it
  /// at the frames that made it); the online time offset shifts the landmark with it.
  Eigen::Vector3d dp_dtime = Eigen::Vector3d::Zero();
};

/// The predicted rectified stereo measurement (u_left, v, u_right) of a world point from a state,
/// and its Jacobians: with respect to the 15-dim error state (position, velocity through the
/// time offset dt = t_state - t_frame, attitude) and to the world point.
/// The body at the frame's time is the state moved back by dt: p - v dt, R exp(-omega dt), with
/// omega the bias-corrected body rate.
struct StereoProjection {
  Eigen::Vector3d z = Eigen::Vector3d::Zero();
  Eigen::Matrix<double, 3, imu::kStateDim> h_state = Eigen::Matrix<double, 3, imu::kStateDim>::Zero();
  Eigen::Matrix3d h_point = Eigen::Matrix3d::Zero();
  double depth = 0.0;  ///< z of the point in the camera
};
/// nullopt when the point is behind (or within 1 cm of) the camera.
[[nodiscard]] std::optional<StereoProjection> project_stereo(
    const imu::NavState& x, double dt, const Eigen::Isometry3d& t_body_cam, const stereo::StereoCalib& calib,
    const Eigen::Vector3d& p_world, const Eigen::Vector3d& omega_body = Eigen::Vector3d::Zero());

/// The camera point (x, y, z) of a rectified stereo measurement (u_left, v, u_right) and its
/// covariance for pixel noise sigma; nullopt for a disparity <= 0.
struct Triangulated {
  Eigen::Vector3d p_cam;
  Eigen::Matrix3d cov;
};
[[nodiscard]] std::optional<Triangulated> triangulate(const stereo::StereoCalib& calib, double u_left, double v,
                                                      double u_right, double pixel_sigma);

/// The corners of `frame` matched across the pair, triangulated in its camera, by track id; those
/// nearer than `min_depth_m` or farther than `max_depth_m` left out.
[[nodiscard]] std::unordered_map<std::uint64_t, Eigen::Vector3d> stereo_points(const TrackedFrame& frame,
                                                                               const stereo::StereoCalib& calib,
                                                                               double min_depth_m = 0.3,
                                                                               double max_depth_m = 25.0);
/// Where the camera of `frame` is relative to the camera `points` are in (T_frame_points), by
/// PnP with RANSAC (OpenCV, 1.5 px, `iterations` at `confidence`) of the frame's corners tracked
/// from them; nullopt with fewer than 12 such corners or 10 inliers.
[[nodiscard]] std::optional<Eigen::Isometry3d> pnp_pose(
    const std::unordered_map<std::uint64_t, Eigen::Vector3d>& points, const TrackedFrame& frame,
    const stereo::StereoCalib& calib, int iterations, double confidence);

struct VisualUpdateStats {
  std::size_t frames = 0;
  std::size_t frames_updated = 0;  ///< frames whose corners updated the filter
  std::size_t corners_used = 0;
  std::size_t corners_gated = 0;  ///< innovation beyond the gate (moving objects, bad tracks)
  std::size_t landmarks_made = 0;
  std::size_t anchors = 0;  ///< times the map was (re)started
  std::int64_t first_anchor_t_ns = 0;
  bool cold_velocity = false;  ///< the first anchor replaced an unknown velocity by the prior
  double time_offset_s = 0.0;  ///< the correction to the given camera time offset in use (s)
};

/// The map of visual fixed points and the update it makes. One per camera rig.
class VisualUpdater {
 public:
  VisualUpdater(const Eigen::Isometry3d& t_body_cam, const stereo::StereoCalib& calib,
                const VisualUpdateSettings& settings = {});
  /// Applies one tracked frame (stamped frame.t_ns, plus the set_time_offset correction) to the
  /// filter, whose state is at state_t_ns; gyro_raw is the gyro's reading there
  /// (the body's rate between the state and the frame). Returns imu::kFlagVision if corners
  /// updated it, imu::kFlagVisionLost otherwise.
  std::uint32_t apply(imu::InsFilter& filter, std::int64_t state_t_ns, const TrackedFrame& frame,
                      const Eigen::Vector3d& gyro_raw = Eigen::Vector3d::Zero());
  /// Every landmark made so far (live and retired), ordered by id.
  [[nodiscard]] std::vector<Landmark> landmarks() const;
  [[nodiscard]] const VisualUpdateStats& stats() const { return stats_; }
  /// The correction to the camera time offset from outside (TimeOffsetEstimator): later frames
  /// are taken as that much later than their stamps, and the live landmarks move with it.
  void set_time_offset(double correction_s);

 private:
  void anchor(imu::InsFilter& filter, std::int64_t t_ns);
  Eigen::Isometry3d t_bc_;
  stereo::StereoCalib calib_;
  VisualUpdateSettings s_;
  std::unordered_map<std::uint64_t, Landmark> live_;
  std::vector<Landmark> retired_;
  VisualUpdateStats stats_;
  int since_anchor_ = -1;  ///< frames since the map was anchored; -1: never
  double td_ = 0.0;        ///< set_time_offset's correction
};

}  // namespace nav4d::vio
