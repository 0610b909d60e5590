/// @file
/// @brief Stereo visual-inertial 4D positioning of an ASL recording: the IMU positioner with the
/// cameras as a reference (visual fixed points), frame by frame in time order. The batch call
/// behind `nav4d run` when a recording has cam0/ and cam1/.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "nav4d/imu/imu_types.hpp"
#include "nav4d/imu/positioner4d.hpp"
#include "nav4d/stereo/stereo_sequence.hpp"
#include "nav4d/vio/landmarks_ply.hpp"
#include "nav4d/vio/stereo_tracker.hpp"
#include "nav4d/vio/time_offset.hpp"
#include "nav4d/vio/visual_update.hpp"

namespace nav4d::vio {

struct VioSettings {
  TrackerSettings tracker;
  VisualUpdateSettings update;
  double camera_time_offset_s = 0.0;  ///< t_imu = t_camera + offset
  /// Estimate the offset online, starting from camera_time_offset_s (TimeOffsetEstimator).
  bool estimate_time_offset = false;
  TimeOffsetSettings time_offset;
  /// Start the filter from the recording's ground truth (rec.truth) at the first frame: its pose,
  /// its velocity by central differences, its biases where it has them (else zero), instead of
  /// the visual-inertial or static start. Separates the start from the drift (`--warm-start`).
  bool warm_start = false;
  std::size_t max_frames = 0;  ///< 0: all
  void validate() const;
};

struct VioStats {
  std::size_t frames = 0;             ///< stereo pairs in the recording's span
  std::size_t frames_used = 0;        ///< pairs whose corners updated the filter
  std::size_t frames_unreadable = 0;  ///< skipped: a PNG absent or not decodable
  std::size_t frames_unmatched = 0;   ///< cam0 images without a cam1 image of the same stamp
  std::size_t frames_missing = 0;     ///< data.csv rows (either camera) whose image file is absent
  double median_tracks = 0.0;         ///< corners per frame
  double median_stereo = 0.0;         ///< corners with a stereo match per frame
  std::size_t lost = 0, rejected_ransac = 0, gated = 0;
  std::size_t landmarks = 0;
  std::size_t anchors = 0;
  std::string initialisation;          ///< how the estimator started (see docs/vio.md)
  double initialised_t_s = 0.0;        ///< first anchor, seconds after the first IMU sample
  double time_offset_s = 0.0;          ///< the offset used at the end: given, plus the online estimate
  bool time_offset_estimated = false;  ///< estimated online (VioSettings::estimate_time_offset)
  double time_offset_sigma_s = 0.0;    ///< its sigma at the end (0 when given or not yet estimated)
  std::size_t time_offset_pairs = 0;   ///< frame pairs in its last fit (0: no estimate, the given one kept)
  double ms_per_frame_median = 0.0;    ///< tracking + update, this thread (decoding runs ahead)
  /// Medians of the stages: pyramid, temporal tracking (LK + RANSAC), detection, stereo matching,
  /// the filter update (with landmark upkeep).
  double ms_pyramid = 0, ms_temporal = 0, ms_detect = 0, ms_stereo = 0, ms_update = 0;
  std::int64_t first_frame_t_ns = 0, last_frame_t_ns = 0;  ///< on the IMU clock
};

struct VioResult {
  imu::Trajectory4D trajectory;  ///< per IMU sample of the camera span (see run_visual_inertial)
  std::vector<Landmark> landmarks;
  VioStats stats;
};

/// A visual-inertial start for a recording that starts moving: the state at the first frame
/// (world z up, yaw that of the first camera, position zero) from stereo odometry over the first
/// frames (PnP against the first frame's triangulated corners) and the IMU between them (gyro
/// bias from the rotations, then velocity and gravity by linear least squares).
struct DynamicInit {
  imu::NavState state;
  std::size_t frames_used = 0;
  double gravity_residual_mps2 = 0.0;  ///< | |g estimated| - g |
};
/// nullopt if fewer than 5 frames hold enough corners or |g| comes out more than 0.5 m/s^2 off.
[[nodiscard]] std::optional<DynamicInit> initialise_dynamic(const std::vector<TrackedFrame>& frames,
                                                            const std::vector<imu::ImuSample>& imu,
                                                            const stereo::StereoCalib& calib,
                                                            const Eigen::Isometry3d& t_body_cam, double gravity);

/// The state of the ground truth at t (body frame): pose linearly interpolated (slerp), velocity
/// from the truth's own or by central differences over +-50 ms, biases where the truth has them.
/// Throws InvalidArgument when t lies outside the truth or the truth has fewer than 2 samples.
[[nodiscard]] imu::NavState truth_state_at(const std::vector<imu::TruthSample>& truth, std::int64_t t_ns);

/// The positioner over `rec` with a stereo sequence as visual fixed points (the frames inside the
/// IMU's span; see the ASL overload for what the result covers).
[[nodiscard]] VioResult run_visual_inertial(const imu::Recording& rec, const stereo::StereoSequence& sequence,
                                            const imu::PositionerSettings& positioner, const VioSettings& settings,
                                            bool smooth = false, const imu::ProgressFn& progress = {});

/// Runs the positioner over `rec` with the stereo frames of `stereo_root` (holding cam0/ and
/// cam1/) as visual fixed points. The filter starts at the recording's start (static alignment)
/// and runs to the last frame; the result covers the span of the frames (first to last), where
/// the cameras hold it. Throws IoError / ParseError for a missing or malformed calibration,
/// InvalidArgument for a rig that cannot be rectified, NoResult if no frame lies in the IMU's span.
[[nodiscard]] VioResult run_visual_inertial(const imu::Recording& rec, const std::filesystem::path& stereo_root,
                                            const imu::PositionerSettings& positioner, const VioSettings& settings,
                                            bool smooth = false, const imu::ProgressFn& progress = {});

}  // namespace nav4d::vio
