/// @file
/// @brief Space-time planning on a grid lattice: safe interval path planning (SIPP, Phillips &
/// Likhachev 2011) and plain space-time A* as its baseline and oracle, on one discretisation
/// (8-connected cells, moves at the lattice speed, waiting in steps of dt); then an
/// acceleration-limited time parameterisation and a continuous-time collision check of every
/// plan. Replanning from a current state when obstacle predictions change.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "nav4d/core/enum_names.hpp"
#include "nav4d/planning/scenario.hpp"

namespace nav4d::planning {

enum class Algorithm { kSipp, kAstar };
inline constexpr EnumNames<Algorithm, 2> kAlgorithmNames{{{Algorithm::kSipp, "sipp"}, {Algorithm::kAstar, "astar"}}};

/// The search's lower bound of the cost to the goal.
enum class Heuristic {
  kTrueDistance,  ///< cost to the goal on the static inflated map (moving obstacles ignored), found lazily
  kOctile,        ///< the textbook octile distance on an empty grid with the lattice's move costs
};
inline constexpr EnumNames<Heuristic, 2> kHeuristicNames{
    {{Heuristic::kTrueDistance, "true-distance"}, {Heuristic::kOctile, "octile"}}};

struct PlannerSettings {
  Algorithm algorithm = Algorithm::kSipp;
  Heuristic heuristic = Heuristic::kTrueDistance;
  double lattice_speed_fraction = 0.8;  ///< lattice moves at this share of max speed (headroom to catch up)
  /// Time steps of a straight move (a diagonal one: ceil(sqrt 2 * n)). 64: the diagonal is 0.5 %
  /// slower than at the lattice speed (6 % with 2 steps, 3/2), waits resolve to 6 ms at 0.25 m
  /// cells (near the tracker's 5 ms); SIPP's cost does not grow with n, space-time A*'s does.
  int steps_per_cell = 64;
  /// Extra inflation of obstacles for tracking, m (>= 0). Unset: the tracker's stopping distance
  /// at lattice speed, v^2 / (2 max_accel), and at least 3/4 of a cell (a straight segment
  /// between free cell centres stays that close to them).
  std::optional<double> margin_m;
  int repairs = 3;                          ///< retries with doubled margin when the check fails, in [0, 16]
  std::size_t max_expansions = 20'000'000;  ///< > 0
  double sample_dt = 0.05;                  ///< output trajectory sampling, s, in [0.001, 1]
  /// Throws InvalidArgument naming the first field out of its range.
  void validate() const;
};

/// One sample of the executed trajectory.
struct TrajectorySample {
  double t = 0;
  Eigen::Vector2d p = Eigen::Vector2d::Zero();
  Eigen::Vector2d v = Eigen::Vector2d::Zero();
};

struct Plan {
  std::vector<TrajectorySample> trajectory;  ///< accel-limited, ends at rest at the goal
  std::vector<Eigen::Vector3d> lattice;      ///< (t, x, y) of the lattice path's states
  double arrival_time = 0;                   ///< trajectory reaches the goal (within 1 cm, at rest), s
  double lattice_arrival_time = 0;
  double length_m = 0;
  double energy = 0;  ///< length + idle_weight * time, the energy measure
  std::size_t expansions = 0;
  double planning_ms = 0;  ///< all of plan(): lattice setup, search, tracking, check
  double search_ms = 0;    ///< the search alone (SIPP or A*), accepted attempt
  double margin_m = 0;     ///< inflation margin of the accepted attempt
  int attempts = 0;
  double max_speed = 0, max_accel = 0;  ///< of the trajectory
  double min_clearance_static_m = 0;    ///< robot surface to nearest occupied cell
  std::vector<double> min_clearance_m;  ///< per obstacle, surface to surface
  [[nodiscard]] double min_clearance_dynamic() const;
};

/// Why there is no plan.
enum class NoPathReason { kBlocked, kHorizon, kExpansionLimit, kSafetyCheck };
[[nodiscard]] std::string to_string(NoPathReason r);

struct PlanOutcome {
  std::optional<Plan> plan;
  NoPathReason reason = NoPathReason::kBlocked;
  std::string message;
  std::size_t expansions = 0;
  double planning_ms = 0;
};

/// Plans a scenario (validated first). Never returns a plan that failed the continuous-time
/// check: it repairs (larger margin) or reports why not.
[[nodiscard]] PlanOutcome plan(const Scenario& scenario, const PlannerSettings& settings = {});

/// Continuous-time check of a trajectory (piecewise linear between samples) against the
/// scenario: fills the clearances, max speed and acceleration of `plan`.
void check_trajectory(const Scenario& scenario, Plan& plan);

/// Replanning hook: keeps the scenario, takes new obstacle predictions and plans again from the
/// robot's current state (position, time and velocity: the new trajectory continues the motion
/// within max_accel).
class Replanner {
 public:
  Replanner(Scenario scenario, PlannerSettings settings);
  /// Replaces the moving obstacles (their predicted waypoints).
  void update_obstacles(std::vector<MovingObstacle> obstacles);
  /// Plans from `position` at time `t`, moving at `velocity`, to the scenario's goal.
  [[nodiscard]] PlanOutcome replan(const Eigen::Vector2d& position, double t,
                                   const Eigen::Vector2d& velocity = Eigen::Vector2d::Zero());
  [[nodiscard]] const Scenario& scenario() const { return scenario_; }

 private:
  Scenario scenario_;
  PlannerSettings settings_;
};

/// A random scenario that SIPP (default PlannerSettings) can solve: tries the seeds
/// settings.seed * 7919 + i for i < max_tries; throws NoResult if none is solvable.
[[nodiscard]] Scenario solvable_random_scenario(const RandomScenarioSettings& settings, int max_tries = 20);

}  // namespace nav4d::planning
