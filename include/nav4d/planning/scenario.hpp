/// @file
/// @brief A navigation problem in space-time: a static occupancy grid (ROS map_server PGM + YAML
/// or an inline grid), a robot with speed and acceleration limits, start and goal, a safety
/// distance, an objective, and moving circular obstacles with timed waypoints. JSON format in
/// docs/planning.md.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "nav4d/core/enum_names.hpp"

namespace nav4d::planning {

/// Occupancy grid; cell (ix, iy) covers [origin + (ix, iy) * res, origin + (ix + 1, iy + 1) * res).
/// Row iy = 0 is the bottom (smallest y), as ROS map_server's origin is the lower-left pixel.
struct GridMap {
  int width = 0;
  int height = 0;
  double resolution = 0.1;                           ///< m per cell
  Eigen::Vector2d origin = Eigen::Vector2d::Zero();  ///< world position of cell (0, 0)'s corner
  std::vector<std::uint8_t> occupied;                ///< width * height, 1 = occupied or unknown
  [[nodiscard]] bool inside(int ix, int iy) const { return ix >= 0 && iy >= 0 && ix < width && iy < height; }
  [[nodiscard]] bool occ(int ix, int iy) const {
    return occupied[static_cast<std::size_t>(iy) * static_cast<std::size_t>(width) + static_cast<std::size_t>(ix)] != 0;
  }
  [[nodiscard]] Eigen::Vector2d center(int ix, int iy) const {
    return origin + resolution * Eigen::Vector2d(ix + 0.5, iy + 0.5);
  }
  /// Distance from a world point to the square of cell (ix, iy) (0 inside it).
  [[nodiscard]] double distance_to_cell(const Eigen::Vector2d& p, int ix, int iy) const {
    const Eigen::Vector2d lo = origin + resolution * Eigen::Vector2d(ix, iy);
    const Eigen::Vector2d hi = lo + Eigen::Vector2d::Constant(resolution);
    return (lo - p).cwiseMax(p - hi).cwiseMax(Eigen::Vector2d::Zero()).norm();
  }
  /// The cell holding a world point, if on the map.
  [[nodiscard]] std::optional<Eigen::Vector2i> cell_of(const Eigen::Vector2d& p) const;
};

/// A circle moving linearly between timed waypoints (t, x, y), resting at the first before its
/// first time and at the last after its last time.
struct MovingObstacle {
  std::string id;
  double radius = 0.3;
  std::vector<Eigen::Vector3d> waypoints;  ///< (t, x, y), t strictly increasing
  [[nodiscard]] Eigen::Vector2d position(double t) const;
  [[nodiscard]] Eigen::Vector2d velocity(double t) const;
};

struct Robot {
  double radius = 0.2;     ///< m
  double max_speed = 0.8;  ///< m/s (below the default c = 1 m/s)
  double max_accel = 1.0;  ///< m/s^2
};

enum class Objective { kTime, kEnergy };
inline constexpr EnumNames<Objective, 2> kObjectiveNames{{{Objective::kTime, "time"}, {Objective::kEnergy, "energy"}}};

struct Scenario {
  GridMap map;
  Robot robot;
  Eigen::Vector2d start = Eigen::Vector2d::Zero();
  Eigen::Vector2d goal = Eigen::Vector2d::Zero();
  double start_time = 0.0;  ///< s
  /// Velocity at start_time, m/s (a robot already moving: a replan); |v| <= max_speed. The
  /// trajectory starts with it and brakes or turns within max_accel.
  Eigen::Vector2d start_velocity = Eigen::Vector2d::Zero();
  double horizon_s = 300.0;  ///< plans must arrive (and stay) before start_time + horizon
  double safety_m = 0.1;     ///< required clearance between robot and obstacle surfaces
  Objective objective = Objective::kTime;
  double idle_weight = 0.2;  ///< energy objective: cost of 1 s in metres of travel
  double c = 1.0;            ///< speed of light for zeta = c t (the run's c)
  std::vector<MovingObstacle> obstacles;
  std::string source;  ///< file it came from (for messages)
  /// Throws InvalidArgument naming the field: start or goal off the map or in collision, an
  /// obstacle on the start at start_time, waypoints out of time order, negative radii or speeds.
  void validate() const;
};

/// Reads a scenario JSON file (map paths relative to it). Throws ParseError / IoError /
/// DataError (what validate() finds, as data) / SuperluminalError naming the file and field.
[[nodiscard]] Scenario read_scenario(const std::filesystem::path& file);
/// The same from a JSON document in memory (a front end's dictionary, serialised): `source` names
/// it in messages, map paths ("yaml") are relative to `base_dir`.
[[nodiscard]] Scenario parse_scenario(std::string_view json_text, const std::string& source,
                                      const std::filesystem::path& base_dir = ".");
/// Reads the "obstacles" array of a JSON file (the format of a scenario's obstacles: perception's
/// obstacles.json, or another scenario file; other fields are ignored), to be merged into a
/// scenario. Obstacles without an id are named "obstacle<first_id + index>". Throws ParseError /
/// IoError naming the file and field, DataError for a negative radius or waypoints out of time
/// order (naming the file); what depends on the scenario (an obstacle on the start, ids given
/// twice) is for validate_read() after the merge.
[[nodiscard]] std::vector<MovingObstacle> read_obstacles(const std::filesystem::path& file, std::size_t first_id = 0);
/// Writes obstacles in the format read_obstacles reads ({"comment", "c", "obstacles": [{"id",
/// "radius", "waypoints": [[t, x, y], ...]}]}), atomically.
void write_obstacles(const std::filesystem::path& file, const std::vector<MovingObstacle>& obstacles, double c,
                     const std::string& comment);
/// Scenario::validate() for a scenario read from files: its InvalidArgument (a value out of range
/// or inconsistent) becomes a DataError, as the value came from a file, not from a caller.
void validate_read(const Scenario& s);
/// Writes a scenario with an inline grid, atomically.
void write_scenario(const std::filesystem::path& file, const Scenario& s);

/// ROS map_server map: YAML (image, resolution, origin, occupied_thresh, free_thresh, negate)
/// with a PGM (P5 or P2). Unknown cells count as occupied.
[[nodiscard]] GridMap read_ros_map(const std::filesystem::path& yaml_file);

struct RandomScenarioSettings {
  int size = 256;            ///< cells per side
  double resolution = 0.25;  ///< m (256 cells: a 64 m square)
  int obstacles = 100;
  double horizon_s = 300.0;
  std::uint64_t seed = 1;
  double static_fill = 0.08;  ///< share of the map covered by static rectangles
};
/// A random scenario (static rectangles, obstacles crossing the map at 0.2..0.8 m/s, start and
/// goal near opposite corners). Solvability is not checked: see planning::solvable_random_scenario (planner.hpp).
[[nodiscard]] Scenario random_scenario(const RandomScenarioSettings& settings);

}  // namespace nav4d::planning
