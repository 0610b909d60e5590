/// @file
/// @brief The trajectory files of a run folder written as the poses come (trajectory.tum,
/// trajectory4d.csv, groundtruth.tum), with what the summary and the pictures need of them kept in
/// bounded memory: the figures, a decimated copy of the trajectory and the accuracy's samples.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <vector>

#include "nav4d/core/frames.hpp"
#include "nav4d/eval/run_scorer.hpp"
#include "nav4d/imu/trajectory_digest.hpp"
#include "nav4d/io/trajectory_io.hpp"

namespace nav4d::runfolder {

struct TrajectoryFolderOptions {
  WorldFrame frame = WorldFrame::kEnu;               ///< the output frame
  std::optional<WorldFrame> truth_frame;             ///< the truth's own (Recording::truth_frame)
  bool keep_poses = false;                           ///< also keep every pose (all_poses())
  std::int64_t head_ns = 0;                          ///< keep the poses and truth of the run's first head_ns
  std::size_t picture_poses = std::size_t{1} << 15;  ///< the decimated copy's capacity
};

/// Writes a positioned recording's trajectory files as its poses and truth come (in time order,
/// any interleaving); nothing appears under the files' names before commit().
class TrajectoryFolder {
 public:
  TrajectoryFolder(const std::filesystem::path& dir, const TrajectoryFolderOptions& options);
  void add_truth(const std::vector<imu::TruthSample>& truth);
  void add_poses(const std::vector<imu::Pose4D>& poses);
  /// Renames the files into place; groundtruth.tum only with at least 3 complete reference poses
  /// (its path is returned then).
  std::optional<std::filesystem::path> commit();
  [[nodiscard]] const imu::TrajectoryFigures& figures() const { return figures_.figures(); }
  [[nodiscard]] std::size_t poses() const { return decimator_.seen(); }
  [[nodiscard]] std::size_t truth_samples() const { return truth_samples_; }
  /// The decimated copy (the whole trajectory up to its capacity) for the pictures and report.
  [[nodiscard]] std::vector<imu::Pose4D> picture_poses() const { return decimator_.poses(); }
  /// The accuracy against the truth seen (nullopt without truth); `heading_free` as score_run.
  [[nodiscard]] std::optional<eval::RunAccuracy> score(bool positions, bool heading_free = false) const;
  /// The grid the score was taken on, s (0: every pose).
  [[nodiscard]] double score_grid_s() const { return scorer_.grid_s(); }
  /// Frees the score's samples and the decimated copy (once score() and picture_poses() are taken).
  void release() {
    scorer_.release();
    decimator_.release();
  }
  /// Every pose (keep_poses) and the head (head_ns) of poses and truth.
  [[nodiscard]] std::vector<imu::Pose4D>& all_poses() { return all_; }
  [[nodiscard]] const std::vector<imu::Pose4D>& head_poses() const { return head_; }
  [[nodiscard]] const std::vector<imu::TruthSample>& head_truth() const { return head_truth_; }
  /// Whether the head is whole: head_ns > 0 and a pose later than the head's span has been added
  /// (its poses and truth then no longer change).
  [[nodiscard]] bool head_complete() const { return head_complete_; }

 private:
  TrajectoryFolderOptions o_;
  io::TrajectoryWriter tum_;
  io::TrajectoryWriter traj4d_;
  std::optional<io::TrajectoryWriter> truth_tum_;
  std::filesystem::path truth_path_;
  std::size_t truth_complete_ = 0;
  std::size_t truth_samples_ = 0;
  imu::FiguresAccumulator figures_;
  imu::TrajectoryDecimator decimator_;
  eval::RunScorer scorer_;
  std::vector<imu::Pose4D> all_, head_;
  std::vector<imu::TruthSample> head_truth_;
  std::optional<std::int64_t> t0_ns_, truth_t0_ns_;
  bool head_complete_ = false;
};

}  // namespace nav4d::runfolder
