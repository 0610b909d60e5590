/// @file
/// @brief The lattice world of one planning attempt: the inflated static map, the safe time
/// intervals of each cell against the moving obstacles, the lattice's moves and their costs.
/// Private to the planning module.
#pragma once
#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <unordered_map>
#include <utility>
#include <vector>

#include "nav4d/planning/scenario.hpp"
#include "obstacle_motion.hpp"

namespace nav4d::planning::detail {

struct Interval {
  int s, e;  // lattice times, inclusive
};

/// The lattice world of one planning attempt.
class World {
 public:
  World(const Scenario& sc, double margin, double dt) : sc_(sc), dt_(dt), margin_(margin) {
    const auto& m = sc.map;
    w_ = m.width;
    h_ = m.height;
    k_max_ = static_cast<int>(std::floor(sc.horizon_s / dt));
    // Static inflation: a cell is blocked if its centre is closer than robot + safety + margin
    // to an occupied cell's square.
    const double infl = sc.robot.radius + sc.safety_m + margin;
    blocked_.assign(static_cast<std::size_t>(w_) * static_cast<std::size_t>(h_), 0);
    const int r = static_cast<int>(std::ceil(infl / m.resolution)) + 1;
    for (int iy = 0; iy < h_; ++iy) {
      for (int ix = 0; ix < w_; ++ix) {
        if (!m.occ(ix, iy)) continue;
        blocked_[idx(ix, iy)] = 1;
        // A free cell's nearest occupied cell has a free (or off-map) 4-neighbour: only those
        // boundary cells can block free cells.
        const auto free_at = [&](int x, int y) { return !m.inside(x, y) || !m.occ(x, y); };
        if (!free_at(ix - 1, iy) && !free_at(ix + 1, iy) && !free_at(ix, iy - 1) && !free_at(ix, iy + 1)) continue;
        for (int y = std::max(0, iy - r); y <= std::min(h_ - 1, iy + r); ++y) {
          for (int x = std::max(0, ix - r); x <= std::min(w_ - 1, ix + r); ++x) {
            auto& b = blocked_[idx(x, y)];
            if (b) continue;
            if (m.distance_to_cell(m.center(x, y), ix, iy) < infl) b = 1;
          }
        }
      }
    }
    // The map border is a wall, as for the continuous-time check: the cells whose centres are
    // within `infl` of it, in a band of `band` cells along each edge.
    const int band = static_cast<int>(std::ceil(infl / m.resolution));
    const auto near_border = [&](int ix, int iy) {
      const double to_border = m.resolution * (std::min(std::min(ix, w_ - 1 - ix), std::min(iy, h_ - 1 - iy)) + 0.5);
      if (to_border < infl) blocked_[idx(ix, iy)] = 1;
    };
    for (int iy = 0; iy < h_; ++iy) {
      if (iy < band || iy >= h_ - band) {
        for (int ix = 0; ix < w_; ++ix) near_border(ix, iy);
      } else {
        for (int ix = 0; ix < std::min(band, w_); ++ix) near_border(ix, iy);
        for (int ix = std::max(band, w_ - band); ix < w_; ++ix) near_border(ix, iy);
      }
    }
    // The start's and the goal's cells stay open: their points are clear of the static map by
    // robot radius + safety distance (Scenario::validate), and there the robot is at its start or
    // slows to rest, where the tracking margin is not needed; the check decides.
    for (const Eigen::Vector2d& p : {sc.start, sc.goal}) {
      const auto c = m.cell_of(p);
      if (c && !m.occ(c->x(), c->y())) blocked_[idx(c->x(), c->y())] = 0;
    }
    // Dynamic obstacles, bucketed by blocks of cells for fast candidate lookup.
    for (std::size_t i = 0; i < sc.obstacles.size(); ++i) {
      double vmax = 0.0;
      for (const auto& p : pieces_of(sc.obstacles[i], static_cast<int>(i))) {
        pieces_.push_back(p);
        vmax = std::max(vmax, p.v.norm());
      }
      radius_.push_back(sc.obstacles[i].radius + sc.robot.radius + sc.safety_m + margin);
      speed_.push_back(vmax);
    }
    bw_ = (w_ + kBlock - 1) / kBlock;
    bh_ = (h_ + kBlock - 1) / kBlock;
    buckets_.resize(static_cast<std::size_t>(bw_) * static_cast<std::size_t>(bh_));
    const double t_end = sc.start_time + sc.horizon_s;
    box_.assign(pieces_.size(), {0.0, -1.0, 0.0, -1.0});  // empty: the piece is never a candidate
    for (std::size_t pi = 0; pi < pieces_.size(); ++pi) {
      const Piece& p = pieces_[pi];
      if (p.t1 < sc.start_time || p.t0 > t_end) continue;
      const double ta = std::max(p.t0, sc.start_time), tb = std::min(p.t1, t_end);
      const Eigen::Vector2d a = p.at(ta);
      const Eigen::Vector2d b = p.at(tb);
      {
        // Where the piece can be within its obstacle's radius of a cell centre during the steps
        // the lattice can use (up to one step past the horizon): a box test before the quadratic.
        const Eigen::Vector2d b2 = p.at(std::min(p.t1, t_end + dt));
        const double rr = radius_[static_cast<std::size_t>(p.obstacle)];
        box_[pi] = {std::min(a.x(), b2.x()) - rr, std::max(a.x(), b2.x()) + rr, std::min(a.y(), b2.y()) - rr,
                    std::max(a.y(), b2.y()) + rr};
      }
      const double grow = radius_[static_cast<std::size_t>(p.obstacle)] + m.resolution * 1.5;
      const double bs = kBlock * m.resolution;
      // Every block within `grow` of the swept segment, row by row: in a row's band (widened by
      // grow) the segment's x-extent, widened by grow, gives the row's blocks. A superset of the
      // swept capsule's blocks, each added once.
      const Eigen::Vector2d qa = (a - m.origin) / bs, qb = (b - m.origin) / bs;
      const double g = grow / bs;
      const int r0 = std::max(0, static_cast<int>(std::floor(std::min(qa.y(), qb.y()) - g)));
      const int r1 = std::min(bh_ - 1, static_cast<int>(std::floor(std::max(qa.y(), qb.y()) + g)));
      for (int row = r0; row <= r1; ++row) {
        const double y0 = row - g, y1 = row + 1 + g;
        double u0 = 0.0, u1 = 1.0;
        const double dy = qb.y() - qa.y();
        if (std::abs(dy) < 1e-12) {
          if (qa.y() < y0 || qa.y() > y1) continue;
        } else {
          u0 = (y0 - qa.y()) / dy;
          u1 = (y1 - qa.y()) / dy;
          if (u0 > u1) std::swap(u0, u1);
          u0 = std::max(u0, 0.0);
          u1 = std::min(u1, 1.0);
          if (u0 > u1) continue;
        }
        const double xa = qa.x() + u0 * (qb.x() - qa.x()), xb = qa.x() + u1 * (qb.x() - qa.x());
        const int c0 = std::max(0, static_cast<int>(std::floor(std::min(xa, xb) - g)));
        const int c1 = std::min(bw_ - 1, static_cast<int>(std::floor(std::max(xa, xb) + g)));
        for (int col = c0; col <= c1; ++col) {
          buckets_[static_cast<std::size_t>(row) * static_cast<std::size_t>(bw_) + static_cast<std::size_t>(col)]
              .push_back(static_cast<int>(pi));
        }
      }
    }
    slab_s_ = std::max(1.0, sc.horizon_s / 64.0);
    n_slabs_ = std::max(1, static_cast<int>(std::ceil(sc.horizon_s / slab_s_)));
    cache_.resize(static_cast<std::size_t>(w_) * static_cast<std::size_t>(h_));
    cached_.assign(cache_.size(), 0);
  }

  [[nodiscard]] std::size_t idx(int x, int y) const {
    return static_cast<std::size_t>(y) * static_cast<std::size_t>(w_) + static_cast<std::size_t>(x);
  }
  [[nodiscard]] bool blocked(int x, int y) const { return !sc_.map.inside(x, y) || blocked_[idx(x, y)] != 0; }
  [[nodiscard]] double time_of(int k) const { return sc_.start_time + k * dt_; }
  [[nodiscard]] int k_max() const { return k_max_; }
  [[nodiscard]] double dt() const { return dt_; }
  [[nodiscard]] int width() const { return w_; }
  [[nodiscard]] int height() const { return h_; }

  /// Safe intervals of lattice times at a cell (sorted, disjoint); empty if statically blocked.
  const std::vector<Interval>& intervals(int x, int y) {
    const std::size_t i = idx(x, y);
    if (cached_[i]) return cache_[i];
    cached_[i] = 1;
    auto& out = cache_[i];
    if (blocked_[i]) return out;
    const Eigen::Vector2d c = sc_.map.center(x, y);
    auto& unsafe = unsafe_;  // scratch kept across cells
    unsafe.clear();
    for (int pi : bucket(x, y)) {
      const auto& reach = box_[static_cast<std::size_t>(pi)];
      if (c.x() < reach[0] || c.x() > reach[1] || c.y() < reach[2] || c.y() > reach[3]) continue;
      const Piece& p = pieces_[static_cast<std::size_t>(pi)];
      const double ts = p.t0 > -kBig / 2 ? p.t0 : 0.0;
      double a = 0, b = 0;
      if (close_interval(p.p0 - c, p.v, ts, p.t0, p.t1, radius_[static_cast<std::size_t>(p.obstacle)], a, b))
        unsafe.emplace_back(a, b);
    }
    std::sort(unsafe.begin(), unsafe.end());
    int start = 0;
    double cur_a = 0, cur_b = -kBig;
    auto flush = [&](double ua, double ub) {
      // Unsafe steps: (T_k, T_k+1) meets (ua, ub).
      const double base = sc_.start_time;
      int k_lo = static_cast<int>(std::floor((ua - base) / dt_)) - 1;
      while (time_of(k_lo + 1) <= ua) ++k_lo;
      int k_hi = static_cast<int>(std::ceil((ub - base) / dt_)) + 1;
      while (k_hi > k_lo && time_of(k_hi) >= ub) --k_hi;
      if (k_hi < 0 || k_lo > k_max_) return;
      if (k_lo >= start) out.push_back({start, std::min(k_lo, k_max_)});
      start = std::max(start, k_hi + 1);
    };
    for (const auto& [a, b] : unsafe) {
      if (a > cur_b) {
        if (cur_b > -kBig / 2) flush(cur_a, cur_b);
        cur_a = a;
        cur_b = b;
      } else {
        cur_b = std::max(cur_b, b);
      }
    }
    if (cur_b > -kBig / 2) flush(cur_a, cur_b);
    if (start <= k_max_) out.push_back({start, k_max_});
    return out;
  }

  /// The robot moving straight from centre a to centre b during [T_k0, T_k1]: clear of every
  /// moving obstacle? If not and `unsafe_steps` is given, it receives how many departures from k0
  /// on (k0, k0 + 1, ...; at least 1) are certainly not clear either: departing Δ later, the
  /// robot passes the point where an obstacle came within D < R of it Δ later, when that obstacle
  /// is within D + v Δ of it (v: the speed of the obstacle's piece while it lasts, then its
  /// highest speed).
  bool edge_ok(int ax, int ay, int bx, int by, int k0, int k1, int* unsafe_steps = nullptr) {
    const Eigen::Vector2d pa = sc_.map.center(ax, ay), pb = sc_.map.center(bx, by);
    const double t0 = time_of(k0), t1 = time_of(k1);
    const Eigen::Vector2d vr = (pb - pa) / (t1 - t0);
    auto check = [&](const std::vector<int>& cand) {
      for (int pi : cand) {
        const Piece& p = pieces_[static_cast<std::size_t>(pi)];
        const double lo = std::max(t0, p.t0), hi = std::min(t1, p.t1);
        if (lo >= hi) continue;
        // d(t) = robot - obstacle = d(lo) + (vr - v)(t - lo)
        const Eigen::Vector2d rl = pa + vr * (lo - t0);
        const Eigen::Vector2d ol = p.at(lo);
        const Eigen::Vector2d d0 = rl - ol, w = vr - p.v;
        const double rr = radius_[static_cast<std::size_t>(p.obstacle)];
        double a = 0, b = 0;
        if (!close_interval(d0, w, lo, lo, hi, rr, a, b)) continue;
        if (unsafe_steps) {
          // The closest approach: at time lo + s, distance D < R (deficit R - D). Departing Δ
          // later, the robot is at the same point at lo + s + Δ, where this piece's obstacle
          // has moved by at most |v| Δ while the piece lasts, and by at most its highest
          // speed after.
          const double ww = w.squaredNorm();
          const double s = ww > 0 ? std::clamp(-d0.dot(w) / ww, 0.0, hi - lo) : 0.0;
          double deficit = rr - (d0 + w * s).norm();
          const double v_piece = p.v.norm(), v_max = speed_[static_cast<std::size_t>(p.obstacle)];
          const double piece_left = p.t1 - (lo + s);  // may be infinite (resting after the last waypoint)
          double delay = 0.0;
          if (v_piece * piece_left >= deficit) {
            delay = deficit / v_piece;
          } else {
            delay = piece_left;
            deficit -= v_piece * piece_left;
            delay += v_max > 0 ? deficit / v_max : 1e12;
          }
          // Departures k0 + i with i dt < delay are not clear (shrunk a little for rounding).
          const double steps = delay / dt_ * (1.0 - 1e-9) - 1e-9;
          *unsafe_steps = std::max(1, static_cast<int>(std::ceil(std::min(steps, 1e9))));
        }
        return false;
      }
      return true;
    };
    // Candidates: the pieces near either end's block during the slabs the move spans.
    const int s0 = slab_of(t0), s1 = slab_of(t1);
    for (int sl = s0; sl <= s1; ++sl) {
      if (!check(slab_bucket(sl, bucket_id(ax, ay)))) return false;
      if (bucket_id(ax, ay) != bucket_id(bx, by) && !check(slab_bucket(sl, bucket_id(bx, by)))) return false;
    }
    return true;
  }

 private:
  static constexpr int kBlock = 8;
  [[nodiscard]] std::size_t bucket_id(int x, int y) const {
    return static_cast<std::size_t>(y / kBlock) * static_cast<std::size_t>(bw_) + static_cast<std::size_t>(x / kBlock);
  }
  const std::vector<int>& bucket(int x, int y) const { return buckets_[bucket_id(x, y)]; }

  [[nodiscard]] int slab_of(double t) const {
    const double u = (t - sc_.start_time) / slab_s_;
    return std::clamp(static_cast<int>(std::floor(u)), 0, n_slabs_ - 1);
  }

  /// The pieces of a block's all-time bucket whose obstacle comes within reach of the block
  /// during one time slab, found when first asked. An edge lasts a fraction of a second, so it
  /// meets far fewer candidates than in the all-time bucket (which the safe intervals need).
  const std::vector<int>& slab_bucket(int slab, std::size_t block) {
    const std::size_t key = static_cast<std::size_t>(slab) * buckets_.size() + block;
    auto it = slab_cache_.find(key);
    if (it != slab_cache_.end()) return it->second;
    const auto& m = sc_.map;
    const double ts = sc_.start_time + slab * slab_s_, te = ts + slab_s_;
    const double bs = kBlock * m.resolution;
    const Eigen::Vector2d lo =
        m.origin + bs * Eigen::Vector2d(static_cast<double>(block % static_cast<std::size_t>(bw_)),
                                        static_cast<double>(block / static_cast<std::size_t>(bw_)));
    const Eigen::Vector2d hi = lo + Eigen::Vector2d(bs, bs);
    std::vector<int> out;
    for (int pi : buckets_[block]) {
      const Piece& p = pieces_[static_cast<std::size_t>(pi)];
      const double ua = std::max(ts, p.t0), ub = std::min(te, p.t1);
      if (ua > ub) continue;
      // The piece's segment during the slab against the block grown by the obstacle's reach.
      const Eigen::Vector2d a = p.at(ua), b = p.at(ub);
      const double grow = radius_[static_cast<std::size_t>(p.obstacle)] + m.resolution * 1.5;
      if (a.cwiseMin(b).x() > hi.x() + grow || a.cwiseMax(b).x() < lo.x() - grow || a.cwiseMin(b).y() > hi.y() + grow ||
          a.cwiseMax(b).y() < lo.y() - grow) {
        continue;
      }
      out.push_back(pi);
    }
    return slab_cache_.emplace(key, std::move(out)).first->second;
  }

  const Scenario& sc_;
  double dt_;
  double margin_;
  int w_ = 0, h_ = 0, k_max_ = 0, bw_ = 0, bh_ = 0;
  std::vector<std::uint8_t> blocked_;
  std::vector<Piece> pieces_;
  std::vector<std::array<double, 4>> box_;  ///< per piece: x_min, x_max, y_min, y_max of its reach
  std::vector<double> radius_;
  std::vector<double> speed_;  ///< per obstacle, its highest speed
  std::vector<std::vector<int>> buckets_;
  double slab_s_ = 1.0;
  int n_slabs_ = 1;
  std::unordered_map<std::size_t, std::vector<int>> slab_cache_;
  std::vector<std::vector<Interval>> cache_;
  std::vector<std::pair<double, double>> unsafe_;
  std::vector<std::uint8_t> cached_;
};

inline constexpr int kDx[8] = {1, -1, 0, 0, 1, 1, -1, -1};
inline constexpr int kDy[8] = {0, 0, 1, -1, 1, -1, 1, -1};

struct Lattice {
  int m_straight = 2, m_diag = 3;  // steps per move
  double len_straight = 0, len_diag = 0;
  double w_len = 0, w_time = 0;  // cost = w_len * length + w_time * time
};

inline bool diagonal_ok(World& w, int x, int y, int d) {
  if (d < 4) return true;
  return !w.blocked(x + kDx[d], y) && !w.blocked(x, y + kDy[d]);
}

/// Calls f(j, k) for every neighbour j of cell i that move k reaches on the static map. Moves
/// are symmetric, so the same serves searches from the goal.
template <class F>
void for_each_move(World& w, std::size_t i, F&& f) {
  const int x = static_cast<int>(i % static_cast<std::size_t>(w.width())),
            y = static_cast<int>(i / static_cast<std::size_t>(w.width()));
  for (int k = 0; k < 8; ++k) {
    const int bx = x + kDx[k], by = y + kDy[k];
    if (w.blocked(bx, by) || !diagonal_ok(w, x, y, k)) continue;
    f(w.idx(bx, by), k);
  }
}

}  // namespace nav4d::planning::detail
