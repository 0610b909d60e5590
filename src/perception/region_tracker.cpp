/// @file
/// @brief The tracker of moving regions over frames.
#include "perception/region_tracker.hpp"

#include <algorithm>
#include <cstddef>

namespace nav4d::perception::detail {

int RegionTracker::nearest_track(const Eigen::Vector3d& p, double t_s, const std::vector<bool>& used) const {
  int best = -1;
  double best_d = gate_m_;
  for (std::size_t k = 0; k < tracks_.size(); ++k) {
    if (used[k]) continue;
    const auto& w = tracks_[k].waypoints.back();
    const Eigen::Vector3d pred = w.tail<3>() + tracks_[k].last_velocity * (t_s - w(0));
    const double d = (pred - p).norm();
    if (d < best_d) {
      best_d = d;
      best = static_cast<int>(k);
    }
  }
  return best;
}

void RegionTracker::associate(std::vector<Region>& regions, double t_s) {
  std::vector<bool> used(tracks_.size(), false);
  for (Region& reg : regions) {
    int best = nearest_track(reg.centroid_w, t_s, used);
    if (best < 0) {
      tracks_.push_back(Track{static_cast<int>(tracks_.size()), 0.0, {}, Eigen::Vector3d::Zero()});
      used.push_back(false);
      best = static_cast<int>(tracks_.size() - 1);
    }
    used[static_cast<std::size_t>(best)] = true;
    Track& tr = tracks_[static_cast<std::size_t>(best)];
    tr.waypoints.emplace_back(t_s, reg.centroid_w.x(), reg.centroid_w.y(), reg.centroid_w.z());
    tr.last_velocity = reg.velocity_w;
    tr.radius_m = std::max(tr.radius_m, reg.radius_m);
    reg.track = tr.id;
  }
}

}  // namespace nav4d::perception::detail
