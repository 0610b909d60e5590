/// @file
/// @brief The model of obstacle motion, the one every user of a moving obstacle's position goes
/// through (MovingObstacle::position and velocity, the lattice world, the trajectory check): each
/// moving obstacle as time pieces of linear motion (at rest before its first and after its last
/// waypoint), and the time interval in which a point is within a distance of such a piece.
/// Private to the planning module.
#pragma once
#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstddef>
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

/// The index of the piece holding time t: the number of waypoints at or before t (0: before the
/// first waypoint; waypoints.size(): at or after the last).
inline std::size_t piece_index(const MovingObstacle& o, double t) {
  const auto& w = o.waypoints;
  return static_cast<std::size_t>(
      std::upper_bound(w.begin(), w.end(), t, [](double v, const Eigen::Vector3d& q) { return v < q(0); }) - w.begin());
}

/// Piece j (0 <= j <= waypoints.size(), waypoints not empty) of an obstacle's motion: piece 0
/// rests at the first waypoint until its time, piece j moves from waypoint j - 1 to waypoint j,
/// the last rests at the last waypoint from its time on. `index` is the obstacle's in its scenario.
inline Piece piece_of(const MovingObstacle& o, std::size_t j, int index = -1) {
  const auto& w = o.waypoints;
  if (j == 0) return {-kBig, w.front()(0), w.front().tail<2>(), Eigen::Vector2d::Zero(), index};
  if (j >= w.size()) return {w.back()(0), kBig, w.back().tail<2>(), Eigen::Vector2d::Zero(), index};
  return {w[j - 1](0), w[j](0), w[j - 1].tail<2>(), (w[j].tail<2>() - w[j - 1].tail<2>()) / (w[j](0) - w[j - 1](0)),
          index};
}

/// All pieces of an obstacle's motion, in time order (waypoints not empty).
inline std::vector<Piece> pieces_of(const MovingObstacle& o, int index) {
  std::vector<Piece> out;
  for (std::size_t j = 0; j <= o.waypoints.size(); ++j) out.push_back(piece_of(o, j, index));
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
