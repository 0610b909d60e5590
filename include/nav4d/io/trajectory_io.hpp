/// @file
/// @brief Trajectory files: TUM (`timestamp x y z qx qy qz qw`, seconds, read by evo), EuRoC
/// ground truth, and nav4d's trajectory4d.csv with the per-sample 4D quantities.
#pragma once

#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "nav4d/core/atomic_file.hpp"
#include "nav4d/core/enum_names.hpp"
#include "nav4d/core/stamped_pose.hpp"
#include "nav4d/imu/positioner4d.hpp"

namespace nav4d::io {

/// Reads a TUM file (space separated, '#' comments) or an EuRoC csv (comma separated, stamps in
/// ns, q_w first), chosen by content. Throws ParseError with file:line on bad rows.
[[nodiscard]] StampedTrajectory read_trajectory(const std::filesystem::path& file);
/// Ground truth from a trajectory file (read_trajectory's formats) whose poses are of a sensor
/// mounted on the body at T_body_sensor (identity: of the body itself), as body poses.
[[nodiscard]] std::vector<imu::TruthSample> read_truth(
    const std::filesystem::path& file, const Eigen::Isometry3d& t_body_sensor = Eigen::Isometry3d::Identity());

/// Whose poses a ground-truth file holds.
enum class GroundTruthFrame { kBody, kCam0 };
inline constexpr EnumNames<GroundTruthFrame, 2> kGroundTruthFrameNames{
    {{GroundTruthFrame::kBody, "body"}, {GroundTruthFrame::kCam0, "cam0"}}};
/// Ground truth from a trajectory file whose poses are of the body, or of an ASL recording's cam0
/// (converted with the T_BS of stereo_root/cam0/sensor.yaml). Throws InvalidArgument for cam0
/// without a stereo_root.
[[nodiscard]] std::vector<imu::TruthSample> read_truth(const std::filesystem::path& file, GroundTruthFrame frame,
                                                       const std::optional<std::filesystem::path>& stereo_root);

/// Writes poses as TUM, atomically. Stamps in seconds with 9 decimals.
void write_tum(const std::filesystem::path& file, const std::vector<imu::Pose4D>& poses);
void write_tum(const std::filesystem::path& file, const StampedTrajectory& poses);

/// The header line of trajectory4d.csv (documented in docs/formats.md).
[[nodiscard]] const char* trajectory4d_header();
/// Writes trajectory4d.csv, atomically.
void write_trajectory4d(const std::filesystem::path& file, const std::vector<imu::Pose4D>& poses);
/// A TUM file or trajectory4d.csv written pose by pose as a run produces them (the same text as
/// write_tum and write_trajectory4d), atomically: nothing appears under the file's name until
/// commit(); destroyed without it, the partial file is removed.
class TrajectoryWriter {
 public:
  enum class Format { kTum, kTrajectory4d };
  TrajectoryWriter(const std::filesystem::path& file, Format format);
  void add(const imu::Pose4D& p);
  /// TUM only (an SE(3) pose has no 4D quantities).
  void add(const StampedPose& p);
  void commit();

 private:
  void flush_if_full();
  AtomicFile file_;
  Format format_;
  std::string buf_;
};
/// Reads trajectory4d.csv back (for `nav4d report` and round-trip tests).
[[nodiscard]] std::vector<imu::Pose4D> read_trajectory4d(const std::filesystem::path& file);
/// The same pose by pose (a file of any length in bounded memory).
void read_trajectory4d(const std::filesystem::path& file, const std::function<void(const imu::Pose4D&)>& each);

/// Converts Pose4D samples to stamped SE(3) poses.
[[nodiscard]] StampedTrajectory to_stamped(const std::vector<imu::Pose4D>& poses);

}  // namespace nav4d::io
