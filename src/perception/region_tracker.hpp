/// @file
/// @brief The tracker of moving regions over frames (private to the perception module).
#pragma once

#include <vector>

#include "nav4d/perception/perceiver.hpp"

namespace nav4d::perception::detail {

/// Follows a frame's moving regions over frames: each region joins the track whose prediction
/// (its last waypoint moved on by its last velocity) lies nearest to the region's centroid within
/// the gate and that no earlier region of the frame took, or starts a new track (ids 0, 1, ... in
/// the order of their start). A track keeps the waypoints (time, centroid), the last region's
/// velocity and the largest radius of its regions.
class RegionTracker {
 public:
  explicit RegionTracker(double gate_m) : gate_m_(gate_m) {}
  /// Joins `regions` (one frame's, in their order) to the tracks at `t_s` (s since the first
  /// frame) and sets each region's `track`.
  void associate(std::vector<Region>& regions, double t_s);
  [[nodiscard]] const std::vector<Track>& tracks() const { return tracks_; }

 private:
  /// The index of the unused track whose prediction at t_s is nearest to `p` within the gate (-1: none).
  [[nodiscard]] int nearest_track(const Eigen::Vector3d& p, double t_s, const std::vector<bool>& used) const;
  double gate_m_;
  std::vector<Track> tracks_;
};

}  // namespace nav4d::perception::detail
