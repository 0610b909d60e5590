/// @file
/// @brief SIPP and space-time A* on one lattice, with the goal-distance heuristic they share.
#include "search.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <deque>
#include <functional>
#include <limits>
#include <queue>
#include <tuple>
#include <unordered_map>

namespace nav4d::planning::detail {

namespace {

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
      const double f = heap_.top().first;
      const std::size_t i = heap_.top().second;  // named, not a binding: the lambda below captures it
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

}  // namespace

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

}  // namespace nav4d::planning::detail
