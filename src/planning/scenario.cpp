/// @file
/// @brief The scenario types' methods and their validation.
#include "nav4d/planning/scenario.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>
#include <string>
#include <utility>

#include "nav4d/core/error.hpp"
#include "nav4d/core/format.hpp"
#include "obstacle_motion.hpp"
#include "scenario_checks.hpp"

namespace nav4d::planning {

std::optional<Eigen::Vector2i> GridMap::cell_of(const Eigen::Vector2d& p) const {
  const Eigen::Vector2d q = (p - origin) / resolution;
  const int ix = static_cast<int>(std::floor(q.x()));
  const int iy = static_cast<int>(std::floor(q.y()));
  if (!inside(ix, iy)) return std::nullopt;
  return Eigen::Vector2i(ix, iy);
}

// The obstacle's motion as the planner models it (obstacle_motion.hpp): the piece holding t.
Eigen::Vector2d MovingObstacle::position(double t) const {
  if (waypoints.empty()) return Eigen::Vector2d::Zero();
  return detail::piece_of(*this, detail::piece_index(*this, t)).at(t);
}

Eigen::Vector2d MovingObstacle::velocity(double t) const {
  if (waypoints.empty()) return Eigen::Vector2d::Zero();
  return detail::piece_of(*this, detail::piece_index(*this, t)).v;
}

namespace {

std::string where(const Scenario& s, const std::string& field) {
  return (s.source.empty() ? std::string("scenario") : s.source) + ": field '" + field + "'";
}

std::string fmt_point(const Eigen::Vector2d& p) {
  std::ostringstream os;
  os << "(" << p.x() << ", " << p.y() << ")";
  return os.str();
}

/// Distance from a point to the nearest occupied cell's square (capped at `cap`).
double static_distance(const GridMap& m, const Eigen::Vector2d& p, double cap) {
  const int r = static_cast<int>(std::ceil(cap / m.resolution)) + 1;
  const Eigen::Vector2d q = (p - m.origin) / m.resolution;
  const int cx = static_cast<int>(std::floor(q.x())), cy = static_cast<int>(std::floor(q.y()));
  double best = cap;
  for (int iy = cy - r; iy <= cy + r; ++iy) {
    for (int ix = cx - r; ix <= cx + r; ++ix) {
      if (!m.inside(ix, iy) || !m.occ(ix, iy)) continue;
      best = std::min(best, m.distance_to_cell(p, ix, iy));
    }
  }
  return best;
}

}  // namespace

void detail::check_obstacle(const MovingObstacle& o, const std::string& file, const std::string& f) {
  const auto field = [&](const std::string& sub) { return file + ": field '" + f + sub + "'"; };
  if (!(o.radius >= 0)) throw InvalidArgument(field(".radius") + " = " + fmt_num(o.radius) + " must be >= 0");
  if (o.waypoints.empty()) throw InvalidArgument(field(".waypoints") + " is empty");
  for (const auto& w : o.waypoints) {
    if (!w.allFinite()) throw InvalidArgument(field(".waypoints") + " holds a non-finite number");
  }
  for (std::size_t k = 1; k < o.waypoints.size(); ++k) {
    if (!(o.waypoints[k](0) > o.waypoints[k - 1](0))) {
      throw InvalidArgument(field(".waypoints[" + std::to_string(k) + "]") + ": t = " + fmt_num(o.waypoints[k](0)) +
                            " is not after the previous waypoint's t = " + fmt_num(o.waypoints[k - 1](0)));
    }
  }
}

void Scenario::validate() const {
  if (map.width <= 0 || map.height <= 0 ||
      map.occupied.size() != static_cast<std::size_t>(map.width) * static_cast<std::size_t>(map.height)) {
    throw InvalidArgument(where(*this, "map") + ": the map is empty");
  }
  if (!(robot.radius >= 0))
    throw InvalidArgument(where(*this, "robot.radius") + " = " + fmt_num(robot.radius) + " must be >= 0");
  if (!(robot.max_speed > 0))
    throw InvalidArgument(where(*this, "robot.max_speed") + " = " + fmt_num(robot.max_speed) + " must be > 0");
  if (!(robot.max_accel > 0))
    throw InvalidArgument(where(*this, "robot.max_accel") + " = " + fmt_num(robot.max_accel) + " must be > 0");
  if (!(safety_m >= 0))
    throw InvalidArgument(where(*this, "safety_distance") + " = " + fmt_num(safety_m) + " must be >= 0");
  if (!(horizon_s > 0)) throw InvalidArgument(where(*this, "horizon_s") + " must be > 0");
  if (!(idle_weight >= 0)) throw InvalidArgument(where(*this, "idle_weight") + " must be >= 0");
  if (!(c > 0)) throw InvalidArgument(where(*this, "c") + " must be > 0");
  if (robot.max_speed >= c) {
    throw SuperluminalError(where(*this, "robot.max_speed") + " = " + fmt_num(robot.max_speed) +
                                " m/s reaches c = " + fmt_num(c) + " m/s: zeta = c t needs v < c (set a larger \"c\")",
                            robot.max_speed, c);
  }
  if (!start_velocity.allFinite() || start_velocity.norm() > robot.max_speed) {
    throw InvalidArgument(where(*this, "start_velocity") + " " + fmt_point(start_velocity) +
                          " m/s must be finite and no faster than robot.max_speed = " + fmt_num(robot.max_speed) +
                          " m/s");
  }
  const double clear = robot.radius + safety_m;
  for (const auto& [name, p] : {std::pair{"start", start}, std::pair{"goal", goal}}) {
    if (!map.cell_of(p)) throw InvalidArgument(where(*this, name) + " " + fmt_point(p) + " is off the map");
    if (static_distance(map, p, clear + 1.0) < clear) {
      throw InvalidArgument(where(*this, name) + " " + fmt_point(p) +
                            " is in collision with the static map (closer than robot radius + safety distance = " +
                            fmt_num(clear, 3) + " m)");
    }
  }
  std::map<std::string, std::size_t> ids;  // id -> index of the obstacle that has it
  for (std::size_t i = 0; i < obstacles.size(); ++i) {
    const auto& o = obstacles[i];
    const std::string f = "obstacles[" + std::to_string(i) + "]";
    detail::check_obstacle(o, source.empty() ? std::string("scenario") : source, f);
    const double d = (o.position(start_time) - start).norm();
    if (d < o.radius + robot.radius) {
      throw InvalidArgument(where(*this, f) + " ('" + o.id + "') covers the start at start_time " +
                            fmt_num(start_time) + " s");
    }
    if (o.id.empty()) continue;  // unnamed (built in code): plan.json names it by its index
    const auto [first, fresh] = ids.emplace(o.id, i);
    if (!fresh) {
      throw InvalidArgument(where(*this, f) + ": id '" + o.id + "' is already the id of obstacles[" +
                            std::to_string(first->second) +
                            "] (ids name the obstacles in plan.json: give each its own)");
    }
  }
}

void validate_read(const Scenario& s) {
  detail::as_data([&] { s.validate(); });
}

}  // namespace nav4d::planning
