/// @file
/// @brief A run's accuracy scored as the run goes (score_run), in bounded memory: the estimate and
/// its reference are kept whole up to a number of poses, and beyond it on a time grid.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "nav4d/core/stamped_pose.hpp"
#include "nav4d/eval/trajectory_metrics.hpp"

namespace nav4d::eval {

/// Collects an estimate and its reference as they come (reference chunks and estimated poses in
/// time order, in any interleaving) and scores them with score_run. Up to `max_poses` estimated
/// poses everything is kept and the score is score_run's over all of them. Beyond, the estimate is
/// kept on a time grid (the first pose at or after each multiple of the grid step after the first
/// pose; the step is 1/512 s doubled until the poses fit: a divisor of the 1 s RPE interval up to
/// 1 s) and the reference around the kept poses (within 5 ms, wider than the association's
/// 3 ms); the errors are then those of the grid's poses: the ATE and RPE statistics of an evenly
/// spaced sample of the poses, the travelled distance that of the sampled reference.
class RunScorer {
 public:
  explicit RunScorer(std::size_t max_poses = std::size_t{1} << 17);
  /// A chunk of the reference (all, scored and complete as reference_trajectory makes them).
  void add_reference(const ReferenceTrajectory& chunk);
  void add_estimate(const StampedPose& p);
  /// score_run over what is kept.
  [[nodiscard]] RunAccuracy score(bool positions, bool heading_free = false) const;
  /// The grid step, s (0: every pose is scored).
  [[nodiscard]] double grid_s() const { return static_cast<double>(slot_ns_) * 1e-9; }
  [[nodiscard]] std::size_t estimate_kept() const { return est_.size(); }
  [[nodiscard]] std::size_t reference_kept() const { return ref_.size(); }
  /// Frees what is kept (after score()).
  void release();

 private:
  struct Ref {
    StampedPose pose;
    bool scored;
    bool complete;
  };
  void coarsen();
  void prune_reference();
  std::size_t max_;
  std::int64_t slot_ns_ = 0;
  std::int64_t t0_ns_ = 0;
  std::int64_t next_ns_ = 0;  ///< the next grid time an estimate is kept at or after
  bool have_t0_ = false;
  std::vector<StampedPose> est_;
  std::vector<Ref> ref_;
  std::size_t ref_checked_ = 0;
  std::size_t ref_after_prune_ = 0;  ///< ref_[0, ref_checked_) is pruned against est_ already
};

}  // namespace nav4d::eval
