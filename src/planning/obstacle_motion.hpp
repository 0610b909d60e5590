/// @file
/// @brief The planner's model of obstacle motion: each moving obstacle as time pieces of linear
/// motion (at rest before its first and after its last waypoint), and the time interval in which a
/// point is within a distance of such a piece. Private to the planning module.
#pragma once
#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <vector>

#include "nav4d/planning/scenario.hpp"

namespace nav4d::planning::detail {

inline constexpr double kBig = 1e18;

/// Obstacle motion on one time piece: p(t) = p0 + v (t - t0) for t in [t0, t1].
struct Piece {
  double t0, t1;
  Eigen::Vector2d p0, v;
  int obstacle;
  /// Position at time t (the first piece, t0 = -inf, stands still at p0).
  [[nodiscard]] Eigen::Vector2d at(double t) const { return p0 + v * (t0 > -kBig / 2 ? t - t0 : 0.0); }
};

inline std::vector<Piece> pieces_of(const MovingObstacle& o, int index) {
  std::vector<Piece> out;
  const auto& w = o.waypoints;
  out.push_back({-kBig, w.front()(0), w.front().tail<2>(), Eigen::Vector2d::Zero(), index});
  for (std::size_t i = 1; i < w.size(); ++i) {
    out.push_back({w[i - 1](0), w[i](0), w[i - 1].tail<2>(),
                   (w[i].tail<2>() - w[i - 1].tail<2>()) / (w[i](0) - w[i - 1](0)), index});
  }
  out.push_back({w.back()(0), kBig, w.back().tail<2>(), Eigen::Vector2d::Zero(), index});
  return out;
}

/// Open time interval (in [lo, hi]) during which |d0 + u (t - ts)| < r, or empty.
inline bool close_interval(const Eigen::Vector2d& d0, const Eigen::Vector2d& u, double ts, double lo, double hi,
                           double r, double& a, double& b) {
  const double uu = u.squaredNorm();
  const double c = d0.squaredNorm() - r * r;
  if (uu < 1e-18) {
    if (c >= 0) return false;
    a = lo;
    b = hi;
    return true;
  }
  const double bd = d0.dot(u);
  const double disc = bd * bd - uu * c;
  if (disc <= 0) return false;
  const double sq = std::sqrt(disc);
  a = std::max(lo, ts + (-bd - sq) / uu);
  b = std::min(hi, ts + (-bd + sq) / uu);
  return a < b;
}

}  // namespace nav4d::planning::detail
