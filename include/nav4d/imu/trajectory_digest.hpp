/// @file
/// @brief What a run keeps of a trajectory too long to hold: its summary figures, accumulated pose
/// by pose, and a decimated copy for the pictures with the extremes and events kept.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "nav4d/imu/pose4d.hpp"

namespace nav4d::imu {

/// TrajectoryFigures accumulated pose by pose (figures_of over all the poses, in O(1) memory).
class FiguresAccumulator {
 public:
  void add(const Pose4D& p);
  [[nodiscard]] const TrajectoryFigures& figures() const { return f_; }

 private:
  TrajectoryFigures f_;
  std::size_t n_ = 0;
  std::int64_t t0_ns_ = 0;
  Eigen::Vector3d prev_p_ = Eigen::Vector3d::Zero();
};

/// A copy of a trajectory with at most about `capacity` poses, for pictures and the report: every
/// stride-th pose (the stride doubles whenever the copy fills), plus the poses that matter whatever
/// the stride: the first and last, the top speed and the Lorentz factor's extremes, the extremes of
/// x, y and z, and the first 64 samples whose speed was clamped at c. A trajectory of at most
/// `capacity` poses is kept whole.
class TrajectoryDecimator {
 public:
  explicit TrajectoryDecimator(std::size_t capacity = std::size_t{1} << 15);
  void add(const Pose4D& p);
  /// The kept poses in time order.
  [[nodiscard]] std::vector<Pose4D> poses() const;
  /// The stride in samples (1 while the whole trajectory is kept).
  [[nodiscard]] std::size_t stride() const { return stride_; }
  [[nodiscard]] std::size_t seen() const { return n_; }
  /// Frees the kept poses (after poses()).
  void release();

 private:
  struct Kept {
    std::size_t index;
    Pose4D pose;
  };
  void keep_extreme(std::size_t slot, bool better);
  std::size_t capacity_;
  std::size_t stride_ = 1;
  std::size_t n_ = 0;
  std::vector<Kept> kept_;                     ///< on the stride
  std::vector<Kept> events_;                   ///< flagged samples
  static constexpr std::size_t kExtremes = 9;  // top speed, gamma min/max, x/y/z min/max, last
  Kept extremes_[kExtremes];
  bool have_extremes_ = false;
  const Pose4D* current_ = nullptr;
};

}  // namespace nav4d::imu
