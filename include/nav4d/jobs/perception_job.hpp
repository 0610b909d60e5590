/// @file
/// @brief Perception over time as a job: a simulated stereo sequence with moving objects along the
/// built-in walk (the default), or an ASL recording's cameras, with the ego-motion taken from the
/// run's 4D trajectory.
#pragma once

#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <vector>

#include "nav4d/imu/imu_types.hpp"
#include "nav4d/imu/positioner4d.hpp"
#include "nav4d/perception/perceiver.hpp"
#include "nav4d/stereo/rectification.hpp"

namespace nav4d::jobs {

struct PerceptionOptions {
  perception::PerceptionSettings settings;
  int every = 5;               ///< write the per-frame pictures of every N-th frame
  double time_offset_s = 0.0;  ///< t_imu = t_camera + offset
  std::size_t max_frames = 0;  ///< 0: all
  /// An ASL recording's pairs matched ahead of the perceiver (some 2.2 MB each at 752x480).
  std::size_t match_ahead = 32;
  /// Pairs another reader of the recording (the VIO's) decoded and holds for this one (some 0.7 MB
  /// each at 752x480: a bounded queue, a slower reader decodes its own).
  std::size_t shared_pairs = 64;
};

/// Built-in default: renders stereo frames of a room with two moving spheres along the simulated
/// walk's true path (camera forward on the body), perceives them with the ego-motion of the
/// estimated `trajectory`, scores against the exact truth, writes DIR (frames/, map4d.ply,
/// obstacles.json) and returns the summary entry.
nlohmann::json perceive_simulated(const imu::Recording& walk, const std::vector<imu::Pose4D>& trajectory,
                                  const std::filesystem::path& dir, const PerceptionOptions& options = {});

/// The perception of an ASL recording's cam0/cam1 (rectified), begun before its trajectory
/// exists: from construction on, the pairs are read and matched on a thread of their own, up to
/// options.match_ahead frames, while the caller estimates the trajectory; `run` perceives them
/// with it.
class AslPerception {
 public:
  /// With `shared`, the pairs another reader of the recording (the VIO's, side 0) decoded are
  /// taken from it rather than decoded again; this reader is side 1.
  explicit AslPerception(const std::filesystem::path& recording, const PerceptionOptions& options = {},
                         std::shared_ptr<stereo::SharedPairs> shared = nullptr);
  ~AslPerception();
  AslPerception(const AslPerception&) = delete;
  AslPerception& operator=(const AslPerception&) = delete;
  /// Ego-motion from `trajectory` (at each frame's stamp plus options.time_offset_s) and cam0's
  /// T_BS; writes DIR and returns the summary entry. Once only.
  nlohmann::json run(const std::vector<imu::Pose4D>& trajectory, const std::filesystem::path& dir,
                     const PerceptionOptions& options);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// An ASL recording's cam0/cam1 (rectified), ego-motion from `trajectory` and cam0's T_BS.
nlohmann::json perceive_asl(const std::filesystem::path& recording, const std::vector<imu::Pose4D>& trajectory,
                            const std::filesystem::path& dir, const PerceptionOptions& options = {});

}  // namespace nav4d::jobs
