/// @file
/// @brief Perception over time (the paper's "Design of 4D-based Robot Perception"): per stereo
/// frame the depth, the ego-motion from the 4D trajectory, the dynamic depth map (measured depth,
/// depth predicted from the previous frame by the ego-motion, their residual), the sensor map
/// (3-D positional change of every pixel's scene point relative to the sensor, and the part the
/// ego-motion does not explain), moving regions with world velocities (also relative to the robot
/// by the Lorentz transformation of Eq. 9), and a voxel-filtered world-frame 4D point cloud.
#pragma once

#include <Eigen/Geometry>
#include <array>
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <future>
#include <memory>
#include <opencv2/core.hpp>
#include <optional>
#include <span>
#include <string>
#include <thread>
#include <vector>

#include "nav4d/perception/cloud4d.hpp"
#include "nav4d/perception/perception_settings.hpp"
#include "nav4d/stereo/rectification.hpp"
#include "nav4d/stereo/sgm_matcher.hpp"
#include "nav4d/stereo/stereo_io.hpp"

namespace nav4d::perception {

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

/// Streaming perception: push rectified stereo frames in time order with the camera's world pose
/// (from the 4D trajectory) and the robot's velocity at that time.
/// The stereo matcher of the perception runs: 96 disparities (depth from f B / 96, 0.5 m on
/// EuRoC: a hand-held camera passes nearer than the 0.75 m of 64), one coarse level and bands of
/// 32 (bands of 16 flag more static pixels as moving on EuRoC MH_01; see docs/benchmarks.md).
[[nodiscard]] stereo::SgmSettings perception_matcher_settings();

/// A rectified stereo frame matched: what perception needs of it besides the pose.
struct MatchedFrame {
  std::int64_t t_ns = 0;
  cv::Mat left;   ///< rectified, 8-bit grey or colour
  cv::Mat gray;   ///< `left` in grey (the same buffer when it is grey)
  cv::Mat depth;  ///< CV_32F m, inf invalid (and beyond the settings' largest depth)
  double valid_share = 0.0;
  double stereo_ms = 0.0;
};

/// The half of a frame's perception that needs no pose: the stereo match and the depth. A
/// FrameMatcher of its own lets frames be matched on one thread while a Perceiver perceives
/// earlier ones on another (MatchAhead).
class FrameMatcher {
 public:
  FrameMatcher(const stereo::StereoCalib& calib, const stereo::SgmSettings& matcher, double max_depth_m);
  /// `left` and `right` rectified 8-bit, of one size.
  [[nodiscard]] MatchedFrame match(std::int64_t t_ns, const cv::Mat& left, const cv::Mat& right);

 private:
  stereo::StereoCalib calib_;
  stereo::SgmMatcher matcher_;
  double max_depth_m_;
};

/// Rectified pairs read and matched on a thread of their own, up to `capacity` frames ahead of
/// the caller (each some 2.2 MB at 752x480: the left image and its depth), so that reading and
/// matching overlap perceiving, and can start before the trajectory the perception needs exists.
class MatchAhead {
 public:
  /// The next pair in time order; nullopt after the last. Called on the matching thread only.
  using Source = std::function<std::optional<stereo::PairReader::Pair>()>;
  struct Item {
    std::int64_t t_ns = 0;
    std::filesystem::path unreadable;  ///< set for a pair that could not be read (then `frame` is empty)
    std::string problem;
    MatchedFrame frame;
  };
  MatchAhead(FrameMatcher matcher, Source source, std::size_t capacity);
  /// Stops the matching thread and waits for it.
  ~MatchAhead();
  MatchAhead(const MatchAhead&) = delete;
  MatchAhead& operator=(const MatchAhead&) = delete;
  /// The next matched pair (waits for it); nullopt after the last. Rethrows what reading or
  /// matching threw.
  [[nodiscard]] std::optional<Item> next();

 private:
  struct State;
  std::unique_ptr<State> state_;
  std::thread thread_;
};

class Perceiver {
 public:
  Perceiver(const stereo::StereoCalib& calib, const stereo::SgmSettings& matcher, const PerceptionSettings& settings);
  /// Waits for the last frame's background cloud insertion.
  ~Perceiver();
  Perceiver(const Perceiver&) = delete;  // a background job refers to this object
  Perceiver& operator=(const Perceiver&) = delete;
  /// `left` and `right` rectified 8-bit; `t_world_cam` the rectified left camera in the world.
  /// The optical flow against the previous frame runs beside the stereo match.
  FrameResult push(std::int64_t t_ns, const cv::Mat& left, const cv::Mat& right, const Eigen::Isometry3d& t_world_cam,
                   const Eigen::Vector3d& robot_velocity_w);
  /// A frame matched already (by a FrameMatcher of the same calibration and settings, e.g. on
  /// another thread through MatchAhead).
  FrameResult push(MatchedFrame frame, const Eigen::Isometry3d& t_world_cam, const Eigen::Vector3d& robot_velocity_w);
  /// A FrameMatcher like this Perceiver's own.
  [[nodiscard]] FrameMatcher matcher() const { return {calib_, matcher_settings_, s_.max_depth_m}; }
  /// The 4D cloud with every pushed frame in it (waits for the last frame's insertion, which runs
  /// in the background while the next frame is matched).
  [[nodiscard]] const Cloud4D& cloud() const {
    wait_cloud();
    return cloud_;
  }
  /// The tracks of the moving regions so far.
  [[nodiscard]] const std::vector<Track>& tracks() const;
  [[nodiscard]] const PerceptionSettings& settings() const { return s_; }

 private:
  stereo::StereoCalib calib_;
  stereo::SgmSettings matcher_settings_;
  FrameMatcher matcher_;
  PerceptionSettings s_;
  Cloud4D cloud_;
  /// OpenCV's DIS optical flow (its buffers reused across frames) and the region tracker
  /// (perceiver.cpp).
  struct Impl;
  std::unique_ptr<Impl> impl_;
  bool have_prev_ = false;
  std::int64_t t0_ns_ = 0, prev_t_ns_ = 0;
  cv::Mat prev_gray_, prev_depth_;
  Eigen::Isometry3d prev_pose_ = Eigen::Isometry3d::Identity();
  void wait_cloud() const;
  /// What needs only the previous frame and the poses (`t_cur_prev` the previous camera in the
  /// current one), on its own thread beside the stereo matcher: the optical flow (current ->
  /// previous gray image, from the rotation's image motion when it is large), the predicted depth
  /// and the previous depth's gradient.
  struct PairWork;
  PairWork pair_work(const cv::Mat& gray, const Eigen::Isometry3d& t_cur_prev);
  /// The motion maps of the frame against the previous one (`pair` the side job's work), its
  /// moving regions and their tracks, into `r`.
  void check_order(std::int64_t t_ns) const;
  /// The rest of push once the frame is matched (`side_job` the flow's, valid after a previous frame).
  FrameResult perceive(MatchedFrame frame, std::future<PairWork> side_job, const Eigen::Isometry3d& t_wc,
                       const Eigen::Vector3d& v_robot, std::chrono::steady_clock::time_point t_start);
  void compare_with_previous(FrameResult& r, const PairWork& pair, std::int64_t t_ns, const Eigen::Isometry3d& t_wc,
                             const Eigen::Vector3d& v_robot);
  /// The frame's points into the 4D cloud, in the background (from the Perceiver's copies of the
  /// frame: call after remembering it).
  void insert_cloud(const cv::Mat& left, const cv::Mat& moving, const Eigen::Isometry3d& t_wc, double zeta);
  mutable std::future<void> cloud_job_;  ///< the last frame's cloud insertion
};

/// Colour-wheel picture of a 3-D flow field (hue = direction in the image plane, saturation =
/// magnitude up to `max_mps`), invalid black, with a wheel legend and the scale in m/s. PNG, atomic.
void write_flow_picture(const std::filesystem::path& file, const cv::Mat& flow, double max_mps,
                        const std::string& title);

}  // namespace nav4d::perception
