/// @file
/// @brief `nav4d plan`: a space-time path among moving obstacles.
#include <iomanip>
#include <iostream>
#include <memory>

#include "commands.hpp"
#include "nav4d/jobs/plan_job.hpp"

namespace nav4d::cli {

void add_plan(CLI::App& app, Registry& registry) {
  struct Args {
    std::string scenario, out = "nav4d-plan", planner = "sipp", heuristic = "true-distance";
    std::vector<std::string> obstacles;
    int random = -1;
    std::uint64_t seed = 1;
    int size = 256;
    double horizon = 300.0;
    double resolution = 0.25;
    int steps_per_cell = planning::PlannerSettings{}.steps_per_cell;
  };
  auto a = std::make_shared<Args>();
  CLI::App* sub = app.add_subcommand("plan", "Space-time path among moving obstacles (SIPP or space-time A*)");
  sub->add_option("scenario", a->scenario, "scenario JSON (docs/planning.md)");
  sub->add_option("--random", a->random, "generate a random solvable scenario with N moving obstacles");
  sub->add_option("--seed", a->seed, "random scenario seed")->capture_default_str();
  sub->add_option("--size", a->size, "random scenario: cells per side")->capture_default_str();
  sub->add_option("--horizon", a->horizon, "random scenario: horizon, s")->capture_default_str();
  sub->add_option("--resolution", a->resolution, "random scenario: cell size, m (0.1: the same crowd 6.25x denser)")
      ->capture_default_str();
  sub->add_option("--planner", a->planner, "sipp or astar")
      ->check(CLI::IsMember({"sipp", "astar"}))
      ->capture_default_str();
  sub->add_option("--heuristic", a->heuristic, "true-distance (cost on the static map, found lazily) or octile")
      ->check(CLI::IsMember({"true-distance", "octile"}))
      ->capture_default_str();
  sub->add_option("--obstacles", a->obstacles,
                  "a file whose \"obstacles\" join the scenario's, e.g. RUN/perception/obstacles.json (repeatable)")
      ->allow_extra_args(false);
  sub->add_option("--steps-per-cell", a->steps_per_cell,
                  "time steps of a straight move (lattice time step = cell / lattice speed / N)")
      ->check(CLI::Range(1, 256))
      ->capture_default_str();
  sub->add_option("--out", a->out, "output folder")->capture_default_str();
  registry.add(sub, [a] {
    jobs::PlanOptions o;
    if (!a->scenario.empty()) o.scenario = a->scenario;
    if (a->random >= 0) o.random_obstacles = a->random;
    o.seed = a->seed;
    o.random_size = a->size;
    o.random_horizon_s = a->horizon;
    o.random_resolution_m = a->resolution;
    o.out_dir = a->out;
    o.obstacle_files.assign(a->obstacles.begin(), a->obstacles.end());
    o.planner.algorithm = a->planner == "astar" ? planning::Algorithm::kAstar : planning::Algorithm::kSipp;
    o.planner.steps_per_cell = a->steps_per_cell;
    o.planner.heuristic = a->heuristic == "octile" ? planning::Heuristic::kOctile : planning::Heuristic::kTrueDistance;
    const auto r = jobs::plan(o);
    const auto& s = r.summary;
    std::cout << std::fixed << std::setprecision(2) << "arrival " << s["travel_time_s"].get<double>()
              << " s after start, length " << s["length_m"].get<double>() << " m, "
              << s["expansions"].get<std::size_t>() << " expansions, " << s["planning_ms"].get<double>()
              << " ms, min clearance "
              << (s["min_clearance_dynamic_m"].is_null()
                      ? s["min_clearance_static_m"].get<double>()
                      : std::min(s["min_clearance_static_m"].get<double>(), s["min_clearance_dynamic_m"].get<double>()))
              << " m\nwrote " << (o.out_dir / "plan.csv").string() << "\nwrote " << r.plan_json.string() << '\n';
    if (r.run_report) std::cout << "the plan joined the run's report: " << r.run_report->string() << '\n';
    return 0;
  });
}

}  // namespace nav4d::cli
