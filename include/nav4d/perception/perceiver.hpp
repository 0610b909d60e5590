/// @file
/// @brief Perception over time (the paper's "Design of 4D-based Robot Perception"): per stereo
/// frame the depth, the ego-motion from the 4D trajectory, the dynamic depth map (measured depth,
/// depth predicted from the previous frame by the ego-motion, their residual), the sensor map
/// (3-D positional change of every pixel's scene point relative to the sensor, and the part the
/// ego-motion does not explain), moving regions with world velocities (also relative to the robot
/// by the Lorentz transformation of Eq. 9), and a voxel-filtered world-frame 4D point cloud.
#pragma once

#include <absl/container/flat_hash_map.h>
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <filesystem>
#include <future>
#include <opencv2/core.hpp>
#include <opencv2/video/tracking.hpp>
#include <span>
#include <vector>

#include "nav4d/stereo/sgm_matcher.hpp"
#include "nav4d/stereo/stereo_io.hpp"

namespace nav4d::perception {

struct PerceptionSettings {
  double c = 1.0;                      ///< speed of light (zeta = c t, Lorentz transformation)
  double sigma_disparity_px = 0.3;     ///< stereo disparity noise: depth sigma = z^2 sigma_d / (f B)
  double sigma_flow_px = 0.5;          ///< optical-flow noise
  double k_sigma = 3.0;                ///< moving if the unexplained displacement's Mahalanobis distance exceeds k
  double min_motion_m = 0.02;          ///< and at least this per frame
  double min_region_share = 0.002;     ///< regions smaller than this share of the image are dropped
  double max_depth_m = 20.0;           ///< points farther are ignored
  double voxel_m = 0.05;               ///< 4D cloud voxel edge (x, y, z)
  double zeta_bin_m = 0.5;             ///< moving points: one voxel per zeta bin (in metres of zeta)
  std::size_t max_voxels = 2'000'000;  ///< memory bound of the 4D cloud
  int cloud_stride = 2;                ///< every n-th pixel in each direction enters the cloud
  double track_gate_m = 0.75;          ///< a region joins a track whose prediction is this close
  /// A region's object: its points within this share of the median depth of it (the rest is
  /// background the object uncovered); they give the centroid and radius. (The velocity is
  /// the median over the whole region: over the object's points alone it was worse, 0.114
  /// against < 0.1 m/s in Perceiver.MovingSphere...)
  double region_depth_window = 0.25;
  double max_object_speed_mps = 5.0;  ///< faster world changes are correspondence failures: no estimate
  /// OpenCV DIS optical-flow preset: cv::DISOpticalFlow::PRESET_ULTRAFAST, _FAST or _MEDIUM.
  int flow_preset = cv::DISOpticalFlow::PRESET_MEDIUM;
  /// Overrides of the preset (negative: the preset's own value). The defaults trade the
  /// preset's dense patches and variational refinement (MEDIUM: stride 3, 25 descent steps, 5
  /// refinement steps) for speed: 4x less flow time, the MH_01 and simulated figures within their
  /// goals (docs/benchmarks.md).
  int flow_patch_stride = 6;           ///< pixels between patch centres, 1..8
  int flow_descent_iterations = 16;    ///< gradient-descent steps per patch
  int flow_refinement_iterations = 0;  ///< variational refinement steps per scale (0: none)
  /// Start the flow from the image motion of the camera's rotation between the frames (from the
  /// poses; depth-free) where that motion reaches flow_prior_min_px somewhere in the image: a
  /// turning camera moves the image by tens of pixels per frame, which the flow's coarse-to-fine
  /// search alone loses in part; below, the flow starts from zero (the prior costs time).
  bool flow_rotation_prior = true;
  double flow_prior_min_px = 24.0;
  void validate() const;
};

/// A moving region of one frame.
struct Region {
  int track = -1;
  std::size_t pixels = 0;         ///< pixels with a depth
  std::size_t object_pixels = 0;  ///< of them, those near the median depth (the object's)
  cv::Rect bbox;
  Eigen::Vector3d centroid_w = Eigen::Vector3d::Zero();        ///< world, m
  Eigen::Vector3d velocity_w = Eigen::Vector3d::Zero();        ///< world, m/s
  Eigen::Vector3d relative_plain = Eigen::Vector3d::Zero();    ///< velocity_w - robot velocity
  Eigen::Vector3d relative_lorentz = Eigen::Vector3d::Zero();  ///< in the robot's frame, Eq. 9 (NaN if |v| >= c)
  bool superluminal = false;  ///< the region's or the robot's speed reached c: no Lorentz result
  double radius_m = 0.0;      ///< horizontal extent of the object's points (90th percentile from the centroid)
};

struct FrameResult {
  std::int64_t t_ns = 0;
  bool has_previous = false;
  cv::Mat depth;             ///< CV_32F m, inf invalid
  cv::Mat predicted_depth;   ///< previous depth moved by the ego-motion (CV_32F, inf none)
  cv::Mat residual;          ///< depth - predicted (CV_32F, NaN where either is missing)
  cv::Mat moving;            ///< CV_8U 255 where the scene point moved
  cv::Mat sensor_flow;       ///< CV_32FC3 m/s: positional change relative to the sensor (camera frame)
  cv::Mat unexplained_flow;  ///< CV_32FC3 m/s: world positional change (ego-motion removed)
  cv::Mat significance;      ///< CV_32F: Mahalanobis distance of that change under the stereo/flow noise
  std::vector<Region> regions;
  Eigen::Isometry3d t_world_cam = Eigen::Isometry3d::Identity();
  Eigen::Vector3d robot_velocity_w = Eigen::Vector3d::Zero();
  double valid_share = 0;            ///< pixels with depth
  double moving_share = 0;           ///< of the pixels with a positional change
  double median_abs_residual_m = 0;  ///< dynamic depth residual, static and moving together
  double stereo_ms = 0, flow_ms = 0, total_ms = 0;
  double rotation_shift_px = 0;  ///< the largest image motion of the camera's rotation since the previous frame
  bool flow_prior_used = false;  ///< the flow started from that motion
};

/// A moving region followed over frames: the obstacle of a plan.
struct Track {
  int id = 0;
  double radius_m = 0;
  std::vector<Eigen::Vector4d> waypoints;  ///< (t s since the first frame, x, y, z) world
  Eigen::Vector3d last_velocity = Eigen::Vector3d::Zero();
};

/// Voxel-filtered world-frame 4D cloud: static points keep one voxel per (x, y, z) cell (latest
/// zeta), moving points one per (x, y, z, zeta bin).
class Cloud4D {
 public:
  explicit Cloud4D(const PerceptionSettings& s) : s_(s) {}
  // Neither copyable nor movable: the cache of the latest voxels points into the maps (and the
  // Perceiver that holds the cloud is neither).
  Cloud4D(const Cloud4D&) = delete;
  Cloud4D& operator=(const Cloud4D&) = delete;
  /// One point of a frame: world position, colour, moving flag.
  struct Point {
    Eigen::Vector3d p_w;
    cv::Vec3b bgr;
    bool moving = false;
  };
  void add(const Eigen::Vector3d& p_w, double zeta, const cv::Vec3b& bgr, bool moving);
  /// A frame's points at one zeta: the same as adding them one by one, with the table lookups
  /// of the points ahead prefetched (they are cache misses in a table of millions of voxels).
  void add(std::span<const Point> points, double zeta);
  [[nodiscard]] std::size_t size() const { return static_.size() + moving_.size(); }
  [[nodiscard]] std::size_t moving_size() const { return moving_.size(); }
  [[nodiscard]] std::size_t dropped() const { return dropped_; }
  /// Binary PLY: float x y z zeta, uchar red green blue moving. Atomic. Returns the point count.
  std::size_t write_ply(const std::filesystem::path& file) const;

 private:
  struct Voxel {
    float x = 0, y = 0, z = 0, zeta = 0;
    std::uint32_t n = 0;
    cv::Vec3b bgr;
  };
  PerceptionSettings s_;
  // Open addressing (one cache miss per lookup where std::unordered_map took two or three: the
  // lookups were 7 % of the perception's CPU time on EuRoC MH_01).
  absl::flat_hash_map<std::uint64_t, Voxel> static_, moving_;
  std::size_t dropped_ = 0;
  struct Last {
    std::uint64_t key = 0;
    Voxel* voxel = nullptr;
  };
  // The voxel of the latest static (0) and moving (1) point. An insertion may move the map's
  // elements: it sets its own map's entry to the new element, and no other entry points there.
  std::array<Last, 2> last_{};
  std::vector<std::uint64_t> keys_;  // scratch of the batch add
  [[nodiscard]] std::uint64_t key_of(const Eigen::Vector3d& p, double zeta, bool moving) const;
  void insert(std::uint64_t key, const Eigen::Vector3d& p, double zeta, const cv::Vec3b& bgr, bool moving);
};

/// Streaming perception: push rectified stereo frames in time order with the camera's world pose
/// (from the 4D trajectory) and the robot's velocity at that time.
/// The stereo matcher of the perception runs: 96 disparities (depth from f B / 96, 0.5 m on
/// EuRoC: a hand-held camera passes nearer than the 0.75 m of 64), one coarse level and bands of
/// 32 (bands of 16 flag more static pixels as moving on EuRoC MH_01; see docs/benchmarks.md).
[[nodiscard]] stereo::SgmSettings perception_matcher_settings();

class Perceiver {
 public:
  Perceiver(const stereo::StereoCalib& calib, const stereo::SgmSettings& matcher, const PerceptionSettings& settings);
  /// Waits for the last frame's background cloud insertion.
  ~Perceiver();
  Perceiver(const Perceiver&) = delete;  // a background job refers to this object
  Perceiver& operator=(const Perceiver&) = delete;
  /// `left` and `right` rectified 8-bit; `t_world_cam` the rectified left camera in the world.
  FrameResult push(std::int64_t t_ns, const cv::Mat& left, const cv::Mat& right, const Eigen::Isometry3d& t_world_cam,
                   const Eigen::Vector3d& robot_velocity_w);
  /// The 4D cloud with every pushed frame in it (waits for the last frame's insertion, which runs
  /// in the background while the next frame is matched).
  [[nodiscard]] const Cloud4D& cloud() const {
    wait_cloud();
    return cloud_;
  }
  [[nodiscard]] const std::vector<Track>& tracks() const { return tracks_; }
  [[nodiscard]] const PerceptionSettings& settings() const { return s_; }

 private:
  stereo::StereoCalib calib_;
  stereo::SgmMatcher matcher_;
  PerceptionSettings s_;
  Cloud4D cloud_;
  cv::Ptr<cv::DISOpticalFlow> flow_;  ///< dense flow, its buffers reused across frames
  std::vector<Track> tracks_;
  bool have_prev_ = false;
  std::int64_t t0_ns_ = 0, prev_t_ns_ = 0;
  cv::Mat prev_gray_, prev_depth_;
  Eigen::Isometry3d prev_pose_ = Eigen::Isometry3d::Identity();
  void wait_cloud() const;
  /// The moving mask opened, its connected regions placed in the world (centroid, radius,
  /// velocity, Lorentz relative velocity) and joined to the tracks; the mask keeps the regions'
  /// pixels.
  void find_regions(FrameResult& r, std::int64_t t_ns, const Eigen::Isometry3d& t_wc, const Eigen::Vector3d& v_robot);
  mutable std::future<void> cloud_job_;  ///< the last frame's cloud insertion
};

/// Colour-wheel picture of a 3-D flow field (hue = direction in the image plane, saturation =
/// magnitude up to `max_mps`), invalid black, with a wheel legend and the scale in m/s. PNG, atomic.
void write_flow_picture(const std::filesystem::path& file, const cv::Mat& flow, double max_mps,
                        const std::string& title);

}  // namespace nav4d::perception
