/// @file
/// @brief A run folder's trajectory files, written as they come.
#include "nav4d/runfolder/trajectory_folder.hpp"

#include "nav4d/runfolder/layout.hpp"

namespace nav4d::runfolder {

TrajectoryFolder::TrajectoryFolder(const std::filesystem::path& dir, const TrajectoryFolderOptions& options)
    : o_(options),
      tum_(dir / run_files::kTrajectoryTum, io::TrajectoryWriter::Format::kTum),
      traj4d_(dir / run_files::kTrajectory4d, io::TrajectoryWriter::Format::kTrajectory4d),
      truth_path_(dir / run_files::kGroundTruthTum),
      decimator_(options.picture_poses) {}

void TrajectoryFolder::add_truth(const std::vector<imu::TruthSample>& truth) {
  if (truth.empty()) return;
  truth_samples_ += truth.size();
  const ReferenceTrajectory ref = imu::reference_trajectory(truth, o_.truth_frame, o_.frame);
  if (!ref.complete.empty() && !truth_tum_) truth_tum_.emplace(truth_path_, io::TrajectoryWriter::Format::kTum);
  for (const auto& p : ref.complete) truth_tum_->add(p);
  truth_complete_ += ref.complete.size();
  scorer_.add_reference(ref);
  if (o_.head_ns > 0) {
    if (!truth_t0_ns_) truth_t0_ns_ = truth.front().t_ns;
    const std::int64_t t0 = *truth_t0_ns_;
    for (const auto& g : truth) {
      if (g.t_ns - t0 <= o_.head_ns) head_truth_.push_back(g);
    }
  }
}

void TrajectoryFolder::add_poses(const std::vector<imu::Pose4D>& poses) {
  if (poses.empty()) return;
  if (!t0_ns_) t0_ns_ = poses.front().t_ns;
  for (const auto& p : poses) {
    tum_.add(p);
    traj4d_.add(p);
    figures_.add(p);
    decimator_.add(p);
    scorer_.add_estimate({p.t_ns, p.p, p.q_world_body});
    if (o_.head_ns > 0) {
      if (p.t_ns - *t0_ns_ <= o_.head_ns) {
        head_.push_back(p);
      } else {
        head_complete_ = true;
      }
    }
  }
  if (o_.keep_poses) all_.insert(all_.end(), poses.begin(), poses.end());
}

std::optional<std::filesystem::path> TrajectoryFolder::commit() {
  tum_.commit();
  traj4d_.commit();
  if (truth_tum_ && truth_complete_ >= 3) {
    truth_tum_->commit();
    return truth_path_;
  }
  truth_tum_.reset();  // fewer than 3 poses: not written
  return std::nullopt;
}

std::optional<eval::RunAccuracy> TrajectoryFolder::score(bool positions, bool heading_free) const {
  if (truth_samples_ == 0) return std::nullopt;
  return scorer_.score(positions, heading_free);
}

}  // namespace nav4d::runfolder
