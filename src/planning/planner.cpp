/// @file
/// @brief SIPP and space-time A* on one lattice, time parameterisation, continuous check.
#include "nav4d/planning/planner.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <deque>
#include <limits>
#include <queue>
#include <tuple>
#include <unordered_map>

#include "nav4d/core/error.hpp"
#include "nav4d/core/format.hpp"

namespace nav4d::planning {
namespace {

constexpr double kBig = 1e18;

/// Obstacle motion on one time piece: p(t) = p0 + v (t - t0) for t in [t0, t1].
struct Piece {
  double t0, t1;
  Eigen::Vector2d p0, v;
  int obstacle;
  /// Position at time t (the first piece, t0 = -inf, stands still at p0).
  [[nodiscard]] Eigen::Vector2d at(double t) const { return p0 + v * (t0 > -kBig / 2 ? t - t0 : 0.0); }
};

std::vector<Piece> pieces_of(const MovingObstacle& o, int index) {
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
bool close_interval(const Eigen::Vector2d& d0, const Eigen::Vector2d& u, double ts, double lo, double hi, double r,
                    double& a, double& b) {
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

constexpr int kDx[8] = {1, -1, 0, 0, 1, 1, -1, -1};
constexpr int kDy[8] = {0, 0, 1, -1, 1, -1, 1, -1};

struct Lattice {
  int m_straight = 2, m_diag = 3;  // steps per move
  double len_straight = 0, len_diag = 0;
  double w_len = 0, w_time = 0;  // cost = w_len * length + w_time * time
};

struct SearchResult {
  bool found = false;
  std::vector<std::array<int, 3>> states;  // (x, y, k), waits implicit between consecutive states
  double cost = 0;
  std::size_t expansions = 0;
  bool hit_limit = false;
};

bool diagonal_ok(World& w, int x, int y, int d) {
  if (d < 4) return true;
  return !w.blocked(x + kDx[d], y) && !w.blocked(x, y + kDy[d]);
}

/// The (x, y, k) states from the start to node `ni` by following parent links.
template <class Node>
std::vector<std::array<int, 3>> backtrack(const std::vector<Node>& nodes, int ni) {
  std::vector<std::array<int, 3>> states;
  for (int c = ni; c >= 0; c = nodes[static_cast<std::size_t>(c)].parent) {
    const Node& m = nodes[static_cast<std::size_t>(c)];
    states.push_back({m.x, m.y, m.k});
  }
  std::reverse(states.begin(), states.end());
  return states;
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

/// The search's lower bound of the cost from a cell to the goal. True distance: the cost on the
/// static (inflated) map with the lattice's move costs, moving obstacles ignored; admissible and
/// consistent, +inf where the goal is statically unreachable. It is found lazily, by an A* from
/// the goal towards the start (octile distance to the start as its heuristic) that is resumed
/// whenever a cell not yet settled is asked for: Silver's reverse resumable A* (Cooperative
/// Pathfinding, 2005). A plan near the straight line settles the cells around it instead of the
/// whole map; a settled cell's cost is exact (the octile bound is consistent). Octile: the
/// textbook distance on an empty grid, computed on the spot.
class GoalDistance {
 public:
  GoalDistance(World& w, const Lattice& L, int sx, int sy, int gx, int gy, Heuristic kind)
      : w_(w), kind_(kind), sx_(sx), sy_(sy), gx_(gx), gy_(gy) {
    c_straight_ = L.w_len * L.len_straight + L.w_time * L.m_straight * w.dt();
    c_diag_ = L.w_len * L.len_diag + L.w_time * L.m_diag * w.dt();
    if (kind_ == Heuristic::kOctile) return;
    const std::size_t n = static_cast<std::size_t>(w.width()) * static_cast<std::size_t>(w.height());
    closed_.assign(n, 0);
    const std::size_t goal = w.idx(gx, gy);
    if (L.w_len == 0.0) {
      // Time objective: every move costs a whole number of lattice steps, so a bucket queue
      // (Dial's, by f = steps + octile steps to the start) replaces the binary heap. Along a
      // move f grows by at most twice the largest move (consistency: it never falls), so that
      // many buckets, used cyclically, hold every pending entry.
      steps_straight_ = L.m_straight;
      steps_diag_ = L.m_diag;
      unit_ = L.w_time * w.dt();
      steps_.assign(n, kNone);
      buckets_.resize(static_cast<std::size_t>(2 * std::max(steps_straight_, steps_diag_) + 1));
      steps_[goal] = 0;
      f_ = octile_steps(gx, gy);
      buckets_[static_cast<std::size_t>(f_) % buckets_.size()].push_back(goal);
      pending_ = 1;
    } else {
      cost_.assign(n, std::numeric_limits<double>::infinity());
      cost_[goal] = 0.0;
      heap_.emplace(octile(gx, gy, sx, sy), goal);
    }
  }

  double operator()(int x, int y) {
    if (kind_ == Heuristic::kOctile) return octile(x, y, gx_, gy_);
    const std::size_t i = w_.idx(x, y);
    if (!closed_[i]) {
      if (!steps_.empty()) {
        settle_steps(i);
      } else {
        settle_costs(i);
      }
    }
    if (!steps_.empty()) return closed_[i] ? steps_[i] * unit_ : std::numeric_limits<double>::infinity();
    return closed_[i] ? cost_[i] : std::numeric_limits<double>::infinity();
  }

 private:
  static constexpr int kNone = std::numeric_limits<int>::max();

  [[nodiscard]] double octile(int x, int y, int tx, int ty) const {
    const int dx = std::abs(x - tx), dy = std::abs(y - ty);
    return std::min(dx, dy) * c_diag_ + (std::max(dx, dy) - std::min(dx, dy)) * c_straight_;
  }
  [[nodiscard]] int octile_steps(int x, int y) const {
    const int dx = std::abs(x - sx_), dy = std::abs(y - sy_);
    return std::min(dx, dy) * steps_diag_ + (std::max(dx, dy) - std::min(dx, dy)) * steps_straight_;
  }
  [[nodiscard]] std::pair<int, int> xy(std::size_t i) const {
    return {static_cast<int>(i % static_cast<std::size_t>(w_.width())),
            static_cast<int>(i / static_cast<std::size_t>(w_.width()))};
  }

  /// Resumes the bucket-queue search until cell `target` is settled or nothing is pending.
  void settle_steps(std::size_t target) {
    while (pending_ > 0 && !closed_[target]) {
      auto& b = buckets_[static_cast<std::size_t>(f_) % buckets_.size()];
      if (b.empty()) {
        ++f_;
        continue;
      }
      const std::size_t i = b.back();
      b.pop_back();
      --pending_;
      const auto [x, y] = xy(i);
      if (closed_[i] || steps_[i] + octile_steps(x, y) != f_) continue;  // settled, or a stale entry
      closed_[i] = 1;
      for_each_move(w_, i, [&](std::size_t j, int k) {
        const int nd = steps_[i] + (k < 4 ? steps_straight_ : steps_diag_);
        if (closed_[j] || nd >= steps_[j]) return;
        steps_[j] = nd;
        const auto [jx, jy] = xy(j);
        buckets_[static_cast<std::size_t>(nd + octile_steps(jx, jy)) % buckets_.size()].push_back(j);
        ++pending_;
      });
    }
  }

  /// The same with real costs (energy objective) and a binary heap.
  void settle_costs(std::size_t target) {
    while (!heap_.empty() && !closed_[target]) {
      const auto [f, i] = heap_.top();
      heap_.pop();
      if (closed_[i]) continue;
      const auto [x, y] = xy(i);
      if (f > cost_[i] + octile(x, y, sx_, sy_)) continue;  // a stale entry
      closed_[i] = 1;
      for_each_move(w_, i, [&](std::size_t j, int k) {
        const double nd = cost_[i] + (k < 4 ? c_straight_ : c_diag_);
        if (closed_[j] || nd >= cost_[j]) return;
        cost_[j] = nd;
        const auto [jx, jy] = xy(j);
        heap_.emplace(nd + octile(jx, jy, sx_, sy_), j);
      });
    }
  }

  World& w_;
  Heuristic kind_;
  int sx_, sy_, gx_, gy_;
  double c_straight_ = 0, c_diag_ = 0;
  std::vector<std::uint8_t> closed_;
  // Time objective: steps per move, the bucket queue and its current f.
  int steps_straight_ = 0, steps_diag_ = 0;
  double unit_ = 0;
  std::vector<int> steps_;
  std::vector<std::vector<std::size_t>> buckets_;
  int f_ = 0;
  std::size_t pending_ = 0;
  // Energy objective.
  std::vector<double> cost_;
  using QE = std::pair<double, std::size_t>;
  std::priority_queue<QE, std::vector<QE>, std::greater<>> heap_;
};

SearchResult sipp_search(World& w, const Lattice& L, int sx, int sy, int gx, int gy, std::size_t limit,
                         Heuristic kind) {
  GoalDistance heuristic(w, L, sx, sy, gx, gy, kind);
  struct Node {
    int x, y, iv, k;
    double g;
    int parent;
  };
  std::vector<Node> nodes;
  // f, then larger g first (deeper nodes break the many ties of a grid), then node id.
  using QE = std::tuple<double, double, int>;
  std::priority_queue<QE, std::vector<QE>, std::greater<>> open;
  // Expanded labels (interval, k, g) of each cell, as a list through `expanded`.
  struct Label {
    int iv, k;
    double g;
    int next;
  };
  std::vector<Label> expanded;
  std::vector<int> head(static_cast<std::size_t>(w.width()) * static_cast<std::size_t>(w.height()), -1);
  SearchResult r;
  const auto& si = w.intervals(sx, sy);
  int start_iv = -1;
  for (std::size_t i = 0; i < si.size(); ++i) {
    if (si[i].s <= 0 && si[i].e >= 0) start_iv = static_cast<int>(i);
  }
  if (start_iv < 0) return r;
  nodes.push_back({sx, sy, start_iv, 0, 0.0, -1});
  open.emplace(heuristic(sx, sy), 0.0, 0);
  const double dt = w.dt();
  // An expanded label of the same (cell, interval) arriving no later and costing no more after
  // waiting dominates.
  auto dominated = [&](std::size_t cell, int iv, int k, double g) {
    for (int e = head[cell]; e >= 0; e = expanded[static_cast<std::size_t>(e)].next) {
      const Label& l = expanded[static_cast<std::size_t>(e)];
      if (l.iv == iv && l.k <= k && l.g + L.w_time * (k - l.k) * dt <= g + 1e-12) return true;
    }
    return false;
  };
  while (!open.empty()) {
    const int ni = std::get<2>(open.top());
    open.pop();
    const Node n = nodes[static_cast<std::size_t>(ni)];
    const std::size_t cell = w.idx(n.x, n.y);
    if (dominated(cell, n.iv, n.k, n.g)) continue;
    expanded.push_back({n.iv, n.k, n.g, head[cell]});
    head[cell] = static_cast<int>(expanded.size() - 1);
    if (n.x == gx && n.y == gy) {
      r.found = true;
      r.cost = n.g;
      r.states = backtrack(nodes, ni);
      return r;
    }
    if (++r.expansions > limit) {
      r.hit_limit = true;
      return r;
    }
    const Interval ia = w.intervals(n.x, n.y)[static_cast<std::size_t>(n.iv)];
    for (int d = 0; d < 8; ++d) {
      const int bx = n.x + kDx[d], by = n.y + kDy[d];
      if (w.blocked(bx, by) || !diagonal_ok(w, n.x, n.y, d)) continue;
      const int m = d < 4 ? L.m_straight : L.m_diag;
      const double len = d < 4 ? L.len_straight : L.len_diag;
      const auto& ivs = w.intervals(bx, by);
      for (std::size_t j = 0; j < ivs.size(); ++j) {
        const Interval ib = ivs[j];
        if (ib.s > ia.e + m) break;
        if (ib.e < n.k + m) continue;
        const int k_first = std::max(n.k, ib.s - m), k_last = std::min(ia.e, ib.e - m);
        for (int k = k_first, unsafe = 1; k <= k_last; k += unsafe) {
          if (!w.edge_ok(n.x, n.y, bx, by, k, k + m, &unsafe)) continue;
          const int ka = k + m;
          const double g = n.g + L.w_len * len + L.w_time * (ka - n.k) * dt;
          if (!dominated(w.idx(bx, by), static_cast<int>(j), ka, g)) {
            nodes.push_back({bx, by, static_cast<int>(j), ka, g, ni});
            open.emplace(g + heuristic(bx, by), -g, static_cast<int>(nodes.size() - 1));
          }
          break;  // the earliest departure dominates later ones into the same interval
        }
      }
    }
  }
  return r;
}

SearchResult astar_search(World& w, const Lattice& L, int sx, int sy, int gx, int gy, std::size_t limit,
                          Heuristic kind) {
  GoalDistance heuristic(w, L, sx, sy, gx, gy, kind);
  struct Node {
    int x, y, k;
    double g;
    int parent;
  };
  std::vector<Node> nodes;
  using QE = std::tuple<double, double, int>;
  std::priority_queue<QE, std::vector<QE>, std::greater<>> open;
  std::unordered_map<std::uint64_t, double> best;
  const auto kk = static_cast<std::uint64_t>(w.k_max() + 1);
  auto key = [&](int x, int y, int k) {
    return static_cast<std::uint64_t>(w.idx(x, y)) * kk + static_cast<std::uint64_t>(k);
  };
  auto interval_at = [&](int x, int y, int k) -> const Interval* {
    for (const auto& iv : w.intervals(x, y)) {
      if (iv.s <= k && k <= iv.e) return &iv;
    }
    return nullptr;
  };
  SearchResult r;
  if (!interval_at(sx, sy, 0)) return r;
  nodes.push_back({sx, sy, 0, 0.0, -1});
  best[key(sx, sy, 0)] = 0.0;
  // Under the time objective a move away and back costs what waiting costs, and the tracker
  // cannot reverse at speed: among equally fast schedules A* takes one with the fewest moves (it
  // waits where SIPP's intervals wait), by a cost per move that sums to less than half a step
  // over any schedule (a move takes at least m_straight steps of the k_max), with the fewest
  // moves left on an open grid (the Chebyshev distance) in the heuristic. On plateaus of equally
  // fast paths this costs A* expansions (docs/benchmarks.md).
  const double move_tie = L.w_len == 0.0 ? 0.5 * w.dt() / (w.k_max() / L.m_straight + 1.0) : 0.0;
  const auto f_of = [&](int x, int y, double g) {
    return g + heuristic(x, y) + move_tie * std::max(std::abs(x - gx), std::abs(y - gy));
  };
  open.emplace(f_of(sx, sy, 0.0), 0.0, 0);
  const double dt = w.dt();
  std::unordered_map<std::uint64_t, char> closed;
  auto push = [&](int x, int y, int k, double g, int parent) {
    const auto kk2 = key(x, y, k);
    const auto it = best.find(kk2);
    if (it != best.end() && it->second <= g + 1e-12) return;
    best[kk2] = g;
    nodes.push_back({x, y, k, g, parent});
    open.emplace(f_of(x, y, g), -g, static_cast<int>(nodes.size() - 1));
  };
  while (!open.empty()) {
    const int ni = std::get<2>(open.top());
    open.pop();
    const Node n = nodes[static_cast<std::size_t>(ni)];
    const auto nk = key(n.x, n.y, n.k);
    if (closed.count(nk)) continue;
    closed[nk] = 1;
    if (n.x == gx && n.y == gy) {
      r.found = true;
      r.cost = n.g;
      r.states = backtrack(nodes, ni);
      // Drop the explicit wait states: keep the state before each move.
      std::vector<std::array<int, 3>> compact;
      for (std::size_t i = 0; i < r.states.size(); ++i) {
        const bool wait_next =
            i + 1 < r.states.size() && r.states[i + 1][0] == r.states[i][0] && r.states[i + 1][1] == r.states[i][1];
        if (!wait_next || i == 0) compact.push_back(r.states[i]);
      }
      r.states = compact;
      return r;
    }
    if (++r.expansions > limit) {
      r.hit_limit = true;
      return r;
    }
    const Interval* here = interval_at(n.x, n.y, n.k);
    if (here && n.k + 1 <= here->e) push(n.x, n.y, n.k + 1, n.g + L.w_time * dt, ni);
    for (int d = 0; d < 8; ++d) {
      const int bx = n.x + kDx[d], by = n.y + kDy[d];
      if (w.blocked(bx, by) || !diagonal_ok(w, n.x, n.y, d)) continue;
      const int m = d < 4 ? L.m_straight : L.m_diag;
      if (n.k + m > w.k_max() || !interval_at(bx, by, n.k + m)) continue;
      if (!w.edge_ok(n.x, n.y, bx, by, n.k, n.k + m)) continue;
      push(bx, by, n.k + m, n.g + L.w_len * (d < 4 ? L.len_straight : L.len_diag) + L.w_time * m * dt + move_tie, ni);
    }
  }
  return r;
}

/// Is the goal reachable at all on the static map (ignoring moving obstacles)?
bool statically_reachable(World& w, int sx, int sy, int gx, int gy) {
  std::vector<std::uint8_t> seen(static_cast<std::size_t>(w.width()) * static_cast<std::size_t>(w.height()), 0);
  std::deque<std::pair<int, int>> q{{sx, sy}};
  seen[w.idx(sx, sy)] = 1;
  while (!q.empty()) {
    const auto [x, y] = q.front();
    q.pop_front();
    if (x == gx && y == gy) return true;
    for (int d = 0; d < 8; ++d) {
      const int bx = x + kDx[d], by = y + kDy[d];
      if (w.blocked(bx, by) || !diagonal_ok(w, x, y, d) || seen[w.idx(bx, by)]) continue;
      seen[w.idx(bx, by)] = 1;
      q.emplace_back(bx, by);
    }
  }
  return false;
}

/// Executes the lattice schedule with bounded speed and acceleration: a tracker with velocity
/// feed-forward; ends at rest at the goal.
std::vector<TrajectorySample> track(const std::vector<Eigen::Vector3d>& ref, const Robot& robot,
                                    const Eigen::Vector2d& v0, double sample_dt, double& arrival) {
  const double h = 0.005;
  const double kp = 2.5;
  // Arc length of the reference at each point, and for each point the arc length of the next
  // stop (a wait or the end), so that the robot brakes in time instead of overshooting.
  std::vector<double> s_at(ref.size(), 0.0), s_stop(ref.size(), 0.0);
  for (std::size_t i = 1; i < ref.size(); ++i) s_at[i] = s_at[i - 1] + (ref[i].tail<2>() - ref[i - 1].tail<2>()).norm();
  s_stop.back() = s_at.back();
  for (std::size_t i = ref.size() - 1; i-- > 0;) {
    const bool still = (ref[i + 1].tail<2>() - ref[i].tail<2>()).norm() < 1e-12;  // a wait starts at i
    s_stop[i] = still ? s_at[i] : s_stop[i + 1];
  }
  auto ref_at = [&](double t, Eigen::Vector2d& p, Eigen::Vector2d& v, double& s_ref, double& s_next_stop) {
    if (t >= ref.back()(0)) {
      p = ref.back().tail<2>();
      v.setZero();
      s_ref = s_next_stop = s_at.back();
      return;
    }
    const auto it =
        std::upper_bound(ref.begin(), ref.end(), t, [](double a, const Eigen::Vector3d& b) { return a < b(0); });
    const auto ib = static_cast<std::size_t>(it - ref.begin());
    const Eigen::Vector3d& b = ref[ib];
    const Eigen::Vector3d& a = ref[ib - 1];
    const double span = b(0) - a(0);
    v = span > 0 ? ((b.tail<2>() - a.tail<2>()) / span).eval() : Eigen::Vector2d::Zero();
    p = a.tail<2>() + v * (t - a(0));
    s_ref = s_at[ib - 1] + (p - a.tail<2>()).norm();
    s_next_stop = s_stop[ib - 1] > s_at[ib - 1] + 1e-12 ? s_stop[ib - 1] : s_stop[ib];
  };
  std::vector<TrajectorySample> out;
  Eigen::Vector2d p = ref.front().tail<2>(), v = v0;
  double t = ref.front()(0);
  const double t_limit = ref.back()(0) + 60.0;
  double next_sample = t;
  arrival = -1;
  const double brake = 0.9 * robot.max_accel;
  out.push_back({t, p, v});
  next_sample += sample_dt;
  while (t < t_limit) {
    Eigen::Vector2d pr, vr;
    double s_ref = 0, s_next = 0;
    ref_at(t, pr, vr, s_ref, s_next);
    Eigen::Vector2d vd = vr + kp * (pr - p);
    // Never faster than what stops the robot at the reference's next stop.
    const double to_stop = std::max(0.0, s_next - s_ref) + (pr - p).norm();
    const double v_cap = std::min(robot.max_speed, std::sqrt(2.0 * brake * to_stop));
    if (vd.norm() > v_cap) vd *= v_cap / vd.norm();
    Eigen::Vector2d a = (vd - v) / h;
    if (a.norm() > robot.max_accel) a *= robot.max_accel / a.norm();
    v += a * h;
    p += v * h;
    t += h;
    if (t + 1e-12 >= next_sample) {
      out.push_back({t, p, v});
      next_sample += sample_dt;
    }
    if (t >= ref.back()(0) && (p - ref.back().tail<2>()).norm() < 0.01 && v.norm() < 0.01) {
      arrival = t;
      break;
    }
  }
  // Settle the last centimetre: one sample later, at rest on the goal.
  out.push_back({out.back().t + sample_dt, ref.back().tail<2>(), Eigen::Vector2d::Zero()});
  return out;
}

}  // namespace

double Plan::min_clearance_dynamic() const {
  double m = std::numeric_limits<double>::infinity();
  for (double c : min_clearance_m) m = std::min(m, c);
  return m;
}

std::string to_string(NoPathReason r) {
  switch (r) {
    case NoPathReason::kBlocked: return "blocked";
    case NoPathReason::kHorizon: return "horizon too short";
    case NoPathReason::kExpansionLimit: return "expansion limit";
    case NoPathReason::kSafetyCheck: return "safety check";
  }
  return "unknown";
}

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
    // The first waypoint later than t (obstacles rest before the first and after the last).
    const auto next_waypoint = [&](double t) {
      return static_cast<std::size_t>(
          std::upper_bound(w.begin(), w.end(), t, [](double v, const Eigen::Vector3d& q) { return v < q(0); }) -
          w.begin());
    };
    const auto pos_at = [&](double t, std::size_t j) -> Eigen::Vector2d {  // j = next_waypoint(t)
      if (j == 0) return w.front().tail<2>();
      if (j == w.size()) return w.back().tail<2>();
      const double u = (t - w[j - 1](0)) / (w[j](0) - w[j - 1](0));
      return w[j - 1].tail<2>() + u * (w[j].tail<2>() - w[j - 1].tail<2>());
    };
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

void PlannerSettings::validate() const {
  if (!(lattice_speed_fraction > 0 && lattice_speed_fraction <= 1)) {
    throw InvalidArgument("lattice_speed_fraction = " + fmt_num(lattice_speed_fraction) + " must be in (0, 1]");
  }
  if (steps_per_cell < 1 || steps_per_cell > 256) {
    throw InvalidArgument("steps_per_cell = " + std::to_string(steps_per_cell) + " must be in [1, 256]");
  }
  if (margin_m && !(*margin_m >= 0 && std::isfinite(*margin_m))) {
    throw InvalidArgument("margin_m = " + fmt_num(*margin_m) + " must be finite and >= 0 (unset: the default)");
  }
  if (repairs < 0 || repairs > 16) {
    throw InvalidArgument("repairs = " + std::to_string(repairs) + " must be in [0, 16]");
  }
  if (max_expansions == 0) throw InvalidArgument("max_expansions = 0 must be > 0");
  if (!(sample_dt >= 0.001 && sample_dt <= 1.0)) {
    throw InvalidArgument("sample_dt = " + fmt_num(sample_dt) + " s must be in [0.001, 1]");
  }
}

PlanOutcome plan(const Scenario& sc, const PlannerSettings& st) {
  const auto t_begin = std::chrono::steady_clock::now();
  sc.validate();
  st.validate();
  const auto& m = sc.map;
  const double v_lat = sc.robot.max_speed * st.lattice_speed_fraction;
  Lattice L;
  const double dt = m.resolution / v_lat / st.steps_per_cell;  // a straight move takes n steps
  if (sc.horizon_s / dt > 1e8) {
    throw InvalidArgument("the horizon of " + fmt_num(sc.horizon_s) + " s holds more than 1e8 lattice steps of " +
                          fmt_num(dt * 1e3, 3) + " ms: use fewer steps_per_cell or a shorter horizon");
  }
  L.m_straight = st.steps_per_cell;
  L.m_diag = static_cast<int>(std::ceil(std::sqrt(2.0) * st.steps_per_cell - 1e-9));
  L.len_straight = m.resolution;
  L.len_diag = m.resolution * std::sqrt(2.0);
  if (sc.objective == Objective::kTime) {
    L.w_time = 1.0;
    L.w_len = 0.0;
  } else {
    L.w_time = sc.idle_weight;
    L.w_len = 1.0;
  }
  const auto s_cell = *m.cell_of(sc.start);
  const auto g_cell = *m.cell_of(sc.goal);
  // Default margin: the tracker's stopping distance at lattice speed, at least 3/4 of a cell
  // (a straight segment between free cell centres stays that close to them).
  double margin = st.margin_m.value_or(std::max(0.75 * m.resolution, v_lat * v_lat / (2.0 * sc.robot.max_accel)));
  PlanOutcome out;
  // A repair only grows the margin, which shrinks the safe space-time (blocked cells, safe
  // intervals and edges of a larger margin are subsets of a smaller one's): once an attempt has
  // no lattice path, no later one has, so the repairs stop there; a search stopped by its
  // expansion limit ends them too (that limit, not the check, is then the reason). After a failed
  // check the check stays the reason, with why the repair found nothing.
  auto give_up = [&](int attempt, NoPathReason reason, const std::string& message) {
    if (attempt == 0) {
      out.reason = reason;
      out.message = message;
    } else {
      out.reason = NoPathReason::kSafetyCheck;
      out.message += "; the repair with margin " + fmt_num(margin, 3) + " m found no path: " + message;
    }
  };
  for (int attempt = 0; attempt <= st.repairs; ++attempt, margin *= 2.0) {
    World w(sc, margin, dt);
    const auto t_search = std::chrono::steady_clock::now();
    const SearchResult r =
        st.algorithm == Algorithm::kSipp
            ? sipp_search(w, L, s_cell.x(), s_cell.y(), g_cell.x(), g_cell.y(), st.max_expansions, st.heuristic)
            : astar_search(w, L, s_cell.x(), s_cell.y(), g_cell.x(), g_cell.y(), st.max_expansions, st.heuristic);
    out.expansions += r.expansions;
    if (!r.found) {
      if (r.hit_limit) {
        give_up(attempt, NoPathReason::kExpansionLimit,
                "stopped after " + std::to_string(st.max_expansions) + " expansions");
      } else if (!statically_reachable(w, s_cell.x(), s_cell.y(), g_cell.x(), g_cell.y())) {
        give_up(attempt, NoPathReason::kBlocked,
                "the static map separates start and goal (with robot radius + safety distance + margin = " +
                    fmt_num(sc.robot.radius + sc.safety_m + margin, 3) + " m)");
      } else {
        give_up(attempt, NoPathReason::kHorizon,
                "moving obstacles block every way to the goal within the horizon of " + fmt_num(sc.horizon_s) + " s");
      }
      break;
    }
    Plan p;
    p.search_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t_search).count();
    p.expansions = out.expansions;
    p.margin_m = margin;
    p.attempts = attempt + 1;
    // Reference: the lattice states (with waits) through their cells' centres, but the start and
    // the goal points in place of their cells' centres (no detour to a centre and back).
    std::vector<Eigen::Vector3d> ref;
    ref.emplace_back(sc.start_time, sc.start.x(), sc.start.y());
    for (std::size_t i = 0; i < r.states.size(); ++i) {
      const auto& s = r.states[i];
      const Eigen::Vector2d c = i == 0 ? sc.start : i + 1 == r.states.size() ? sc.goal : m.center(s[0], s[1]);
      // Arrival time of state i; departure is the next state's time minus its move steps.
      const double t_arr = w.time_of(s[2]);
      if (i > 0 || t_arr > ref.back()(0)) ref.emplace_back(std::max(t_arr, ref.back()(0) + 1e-6), c.x(), c.y());
      if (i + 1 < r.states.size()) {
        const auto& nx = r.states[i + 1];
        const int mv = (nx[0] != s[0] && nx[1] != s[1]) ? L.m_diag : L.m_straight;
        const double t_dep = w.time_of(nx[2] - mv);
        if (t_dep > ref.back()(0) + 1e-9) ref.emplace_back(t_dep, c.x(), c.y());
      }
      p.lattice.emplace_back(t_arr, m.center(s[0], s[1]).x(), m.center(s[0], s[1]).y());
    }
    if ((sc.goal - ref.back().tail<2>()).norm() > 1e-9) {
      ref.emplace_back(ref.back()(0) + (sc.goal - ref.back().tail<2>()).norm() / v_lat, sc.goal.x(), sc.goal.y());
    }
    p.lattice_arrival_time = ref.back()(0);
    double arrival = -1;
    p.trajectory = track(ref, sc.robot, sc.start_velocity, st.sample_dt, arrival);
    p.arrival_time = arrival;
    check_trajectory(sc, p);
    p.energy = p.length_m + sc.idle_weight * (p.arrival_time - sc.start_time);
    const bool safe = p.min_clearance_dynamic() >= sc.safety_m && p.min_clearance_static_m >= sc.safety_m &&
                      arrival > 0 && p.arrival_time <= sc.start_time + sc.horizon_s;
    if (!safe) {
      out.reason = NoPathReason::kSafetyCheck;
      out.message = "the acceleration-limited trajectory came within " +
                    fmt_num(std::min(p.min_clearance_dynamic(), p.min_clearance_static_m), 3) +
                    " m of an obstacle (safety distance " + fmt_num(sc.safety_m) + " m) with margin " +
                    fmt_num(margin, 3) + " m";
      continue;
    }
    p.planning_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t_begin).count();
    out.plan = std::move(p);
    break;
  }
  out.planning_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t_begin).count();
  if (out.plan) out.plan->planning_ms = out.planning_ms;
  return out;
}

Replanner::Replanner(Scenario scenario, PlannerSettings settings)
    : scenario_(std::move(scenario)), settings_(settings) {}

void Replanner::update_obstacles(std::vector<MovingObstacle> obstacles) { scenario_.obstacles = std::move(obstacles); }

PlanOutcome Replanner::replan(const Eigen::Vector2d& position, double t, const Eigen::Vector2d& velocity) {
  Scenario s = scenario_;
  s.horizon_s = std::max(1.0, scenario_.start_time + scenario_.horizon_s - t);
  s.start = position;
  s.start_time = t;
  s.start_velocity = velocity;
  return plan(s, settings_);
}

Scenario solvable_random_scenario(const RandomScenarioSettings& settings, int max_tries) {
  RandomScenarioSettings rs = settings;
  for (int i = 0; i < max_tries; ++i) {
    rs.seed = settings.seed * std::uint64_t{7919} + static_cast<std::uint64_t>(i);
    Scenario s = random_scenario(rs);
    if (plan(s).plan) return s;
  }
  throw NoResult("no solvable random scenario in " + std::to_string(max_tries) + " tries from seed " +
                 std::to_string(settings.seed));
}

}  // namespace nav4d::planning
