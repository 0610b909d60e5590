/// @file
/// @brief The searches over the lattice world: SIPP (safe intervals) and space-time A*, sharing
/// the lattice, its moves and the goal-distance heuristic; and the static reachability test.
/// Private to the planning module.
#pragma once
#include <array>
#include <cstddef>
#include <vector>

#include "lattice_world.hpp"
#include "nav4d/planning/planner.hpp"

namespace nav4d::planning::detail {

struct SearchResult {
  bool found = false;
  std::vector<std::array<int, 3>> states;  // (x, y, k), waits implicit between consecutive states
  double cost = 0;
  std::size_t expansions = 0;
  bool hit_limit = false;
};

/// SIPP from (sx, sy) at lattice time 0 to the goal cell, at most `limit` expansions.
SearchResult sipp_search(World& w, const Lattice& L, int sx, int sy, int gx, int gy, std::size_t limit, Heuristic kind);
/// Space-time A* over (x, y, k) on the same lattice, for comparison with SIPP.
SearchResult astar_search(World& w, const Lattice& L, int sx, int sy, int gx, int gy, std::size_t limit,
                          Heuristic kind);
/// Is the goal reachable at all on the static map (ignoring moving obstacles)?
bool statically_reachable(World& w, int sx, int sy, int gx, int gy);

}  // namespace nav4d::planning::detail
