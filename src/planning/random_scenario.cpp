/// @file
/// @brief Random scenarios (static rectangles, obstacles crossing the map) and random solvable ones.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <string>

#include "nav4d/core/error.hpp"
#include "nav4d/planning/planner.hpp"
#include "nav4d/planning/scenario.hpp"

namespace nav4d::planning {

Scenario random_scenario(const RandomScenarioSettings& rs) {
  if (rs.size < 16 || rs.obstacles < 0 || !(rs.resolution > 0) || !(rs.horizon_s > 0)) {
    throw InvalidArgument("random scenario: size must be >= 16, obstacles >= 0, resolution and horizon > 0");
  }
  // Checked before allocating: the planner's lattice world keeps about 30 bytes per cell.
  if (rs.size > 8192) {
    throw InvalidArgument("random scenario: size = " + std::to_string(rs.size) +
                          " cells per side must be <= 8192 (67 M cells, about 2 GB for the planner)");
  }
  std::mt19937_64 rng(rs.seed);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  Scenario s;
  s.source = "random scenario (seed " + std::to_string(rs.seed) + ")";
  s.map.width = s.map.height = rs.size;
  s.map.resolution = rs.resolution;
  s.map.occupied.assign(static_cast<std::size_t>(rs.size) * static_cast<std::size_t>(rs.size), 0);
  const double side = rs.size * rs.resolution;
  s.start = Eigen::Vector2d(0.06, 0.06) * side;
  s.goal = Eigen::Vector2d(0.94, 0.94) * side;
  s.horizon_s = rs.horizon_s;
  // Static rectangles, kept away from start and goal.
  const double target = rs.static_fill * rs.size * rs.size;
  double filled = 0;
  for (int tries = 0; filled < target && tries < 10000; ++tries) {
    const int w = 3 + static_cast<int>(u01(rng) * rs.size / 12.0), h = 3 + static_cast<int>(u01(rng) * rs.size / 12.0);
    const int x0 = static_cast<int>(u01(rng) * (rs.size - w)), y0 = static_cast<int>(u01(rng) * (rs.size - h));
    const Eigen::Vector2d c = s.map.center(x0 + w / 2, y0 + h / 2);
    if ((c - s.start).norm() < 0.12 * side || (c - s.goal).norm() < 0.12 * side) continue;
    for (int iy = y0; iy < y0 + h; ++iy) {
      for (int ix = x0; ix < x0 + w; ++ix) {
        auto& cell = s.map.occupied[static_cast<std::size_t>(iy) * static_cast<std::size_t>(rs.size) +
                                    static_cast<std::size_t>(ix)];
        if (!cell) filled += 1;
        cell = 1;
      }
    }
  }
  // Moving obstacles: random walks through the map at 0.2..0.8 m/s, waypoints every few metres.
  for (int i = 0; i < rs.obstacles; ++i) {
    MovingObstacle o;
    o.id = std::to_string(i);
    o.id.insert(0, 1, 'o');
    o.radius = 0.2 + 0.2 * u01(rng);
    Eigen::Vector2d p;
    do {
      p = Eigen::Vector2d(u01(rng), u01(rng)) * side;
    } while ((p - s.start).norm() < 2.0);
    double t = 0;
    o.waypoints.emplace_back(t, p.x(), p.y());
    const double speed = 0.2 + 0.6 * u01(rng);
    while (t < rs.horizon_s) {
      const Eigen::Vector2d q = Eigen::Vector2d(u01(rng), u01(rng)) * side;
      t += std::max(0.5, (q - p).norm() / speed);
      p = q;
      o.waypoints.emplace_back(t, p.x(), p.y());
    }
    s.obstacles.push_back(std::move(o));
  }
  return s;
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
