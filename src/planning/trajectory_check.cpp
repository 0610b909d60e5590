/// @file
/// @brief The continuous-time check of a trajectory against a scenario's map and obstacles.
#include <algorithm>
#include <cmath>
#include <limits>
#include <unordered_map>
#include <vector>

#include "nav4d/planning/planner.hpp"
#include "obstacle_motion.hpp"

namespace nav4d::planning {

void check_trajectory(const Scenario& sc, Plan& plan) {
  const auto& tr = plan.trajectory;
  plan.min_clearance_m.assign(sc.obstacles.size(), std::numeric_limits<double>::infinity());
  plan.max_speed = 0;
  plan.max_accel = 0;
  plan.length_m = 0;
  double stat = std::numeric_limits<double>::infinity();
  const auto& m = sc.map;
  // Occupied squares near each visited cell, found once per cell.
  const int reach = static_cast<int>(std::ceil((sc.robot.radius + sc.safety_m + 0.5) / m.resolution)) + 1;
  std::unordered_map<std::size_t, std::vector<Eigen::Vector2i>> near;
  for (std::size_t i = 0; i < tr.size(); ++i) {
    plan.max_speed = std::max(plan.max_speed, tr[i].v.norm());
    if (i > 0) {
      const double dtt = tr[i].t - tr[i - 1].t;
      if (dtt > 1e-9) plan.max_accel = std::max(plan.max_accel, (tr[i].v - tr[i - 1].v).norm() / dtt);
      plan.length_m += (tr[i].p - tr[i - 1].p).norm();
    }
    const Eigen::Vector2d q = (tr[i].p - m.origin) / m.resolution;
    const int cx = static_cast<int>(std::floor(q.x())), cy = static_cast<int>(std::floor(q.y()));
    const std::size_t key = static_cast<std::size_t>(cy + reach) * static_cast<std::size_t>(m.width + 2 * reach + 1) +
                            static_cast<std::size_t>(cx + reach);
    auto it = near.find(key);
    if (it == near.end()) {
      std::vector<Eigen::Vector2i> cells;
      for (int iy = cy - reach; iy <= cy + reach; ++iy) {
        for (int ix = cx - reach; ix <= cx + reach; ++ix) {
          if (m.inside(ix, iy) && m.occ(ix, iy)) cells.emplace_back(ix, iy);
        }
      }
      it = near.emplace(key, std::move(cells)).first;
    }
    for (const auto& c : it->second) stat = std::min(stat, m.distance_to_cell(tr[i].p, c.x(), c.y()) - sc.robot.radius);
    // The map border counts as a wall.
    const Eigen::Vector2d lo = m.origin, hi = m.origin + m.resolution * Eigen::Vector2d(m.width, m.height);
    stat = std::min(stat, std::min((tr[i].p - lo).minCoeff(), (hi - tr[i].p).minCoeff()) - sc.robot.radius);
  }
  plan.min_clearance_static_m = stat;
  // Dynamic clearance, continuous in time: robot and obstacles linear between samples and
  // obstacle waypoints; the minimum of each linear piece in closed form. Samples and waypoints
  // are both in time order, so one pass per obstacle. Chunks of segments whose bounding circle
  // is farther from the obstacle's (over the chunk's time span) than the best distance so far
  // cannot hold the minimum and are skipped: exact, and most obstacles are far.
  constexpr std::size_t kChunk = 16;
  struct Chunk {
    Eigen::Vector2d c;
    double r;
  };
  std::vector<Chunk> chunks;
  for (std::size_t i0 = 0; i0 + 1 < tr.size(); i0 += kChunk) {
    const std::size_t i1 = std::min(i0 + kChunk, tr.size() - 1);
    Eigen::Vector2d lo = tr[i0].p, hi = tr[i0].p;
    for (std::size_t i = i0; i <= i1; ++i) {
      lo = lo.cwiseMin(tr[i].p);
      hi = hi.cwiseMax(tr[i].p);
    }
    chunks.push_back({0.5 * (lo + hi), 0.5 * (hi - lo).norm()});
  }
  std::vector<std::pair<double, std::size_t>> order;  // (lower bound, chunk)
  for (std::size_t oi = 0; oi < sc.obstacles.size(); ++oi) {
    const auto& o = sc.obstacles[oi];
    const auto& w = o.waypoints;
    // The first waypoint later than t, which is the index of the motion piece holding t
    // (obstacle_motion.hpp; obstacles rest before the first and after the last waypoint).
    const auto next_waypoint = [&](double t) { return detail::piece_index(o, t); };
    // The obstacle's position at t, j = next_waypoint(t): the planner's model of its motion.
    const auto pos_at = [&](double t, std::size_t j) { return detail::piece_of(o, j).at(t); };
    // Lower bound of the distance per chunk: robot circle against the obstacle's circle over the
    // chunk's time span (its positions at both ends and the waypoints between).
    order.clear();
    for (std::size_t c = 0; c < chunks.size(); ++c) {
      const std::size_t i0 = c * kChunk, i1 = std::min(i0 + kChunk, tr.size() - 1);
      const double ta = tr[i0].t, tb = tr[i1].t;
      std::size_t j = next_waypoint(ta);
      Eigen::Vector2d lo = pos_at(ta, j), hi = lo;
      for (; j < w.size() && w[j](0) < tb; ++j) {
        lo = lo.cwiseMin(w[j].tail<2>());
        hi = hi.cwiseMax(w[j].tail<2>());
      }
      const Eigen::Vector2d e = pos_at(tb, next_waypoint(tb));
      lo = lo.cwiseMin(e);
      hi = hi.cwiseMax(e);
      order.emplace_back((chunks[c].c - 0.5 * (lo + hi)).norm() - chunks[c].r - 0.5 * (hi - lo).norm(), c);
    }
    std::sort(order.begin(), order.end());
    // Chunks nearest first; once a chunk's bound exceeds the best distance, none can beat it.
    double best = std::numeric_limits<double>::infinity();
    for (const auto& [bound, c] : order) {
      if (bound > best) break;
      const std::size_t i0 = c * kChunk, i1 = std::min(i0 + kChunk, tr.size() - 1);
      std::size_t wi = next_waypoint(tr[i0].t);
      for (std::size_t i = i0; i < i1; ++i) {
        const double span = tr[i + 1].t - tr[i].t;
        if (span <= 0) continue;
        auto rp = [&](double t) { return (tr[i].p + (tr[i + 1].p - tr[i].p) * ((t - tr[i].t) / span)).eval(); };
        while (wi < w.size() && w[wi](0) <= tr[i].t) ++wi;
        double a = tr[i].t;
        Eigen::Vector2d da = rp(a) - pos_at(a, wi);
        // Pieces of this segment split at the obstacle's waypoints; closed-form minimum of each.
        while (true) {
          double b = tr[i + 1].t;
          if (wi < w.size() && w[wi](0) < b) b = w[wi](0);
          std::size_t jb = wi;
          while (jb < w.size() && w[jb](0) <= b) ++jb;
          const Eigen::Vector2d db = rp(b) - pos_at(b, jb);
          const Eigen::Vector2d u = db - da;
          const double uu = u.squaredNorm();
          const double s = uu > 1e-18 ? std::clamp(-da.dot(u) / uu, 0.0, 1.0) : 0.0;
          best = std::min(best, (da + s * u).norm());
          if (b >= tr[i + 1].t || jb == wi) break;
          wi = jb;
          a = b;
          da = db;
        }
      }
    }
    plan.min_clearance_m[oi] = best - o.radius - sc.robot.radius;
  }
}
}  // namespace nav4d::planning
