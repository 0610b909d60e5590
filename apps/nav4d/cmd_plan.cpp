/// @file
/// @brief `nav4d plan`: a space-time path among moving obstacles.
#include <iomanip>
#include <iostream>
#include <memory>

#include "commands.hpp"
#include "nav4d/jobs/plan_job.hpp"
#include "nav4d/runfolder/layout.hpp"

namespace nav4d::cli {

void add_plan(CLI::App& app, Registry& registry) {
  struct Args {
    std::string scenario;
    std::vector<std::string> obstacles;
    int random = -1;
    planning::RandomScenarioSettings random_settings;  ///< bound directly: one default for each
  };
  auto a = std::make_shared<Args>();
  auto opt = std::make_shared<jobs::PlanOptions>();  // bound directly: one default for each
  CLI::App* sub = app.add_subcommand("plan", "Space-time path among moving obstacles (SIPP or space-time A*)");
  sub->add_option("scenario", a->scenario, "scenario JSON (docs/planning.md)");
  sub->add_option("--random", a->random, "generate a random solvable scenario with N moving obstacles");
  sub->add_option("--seed", a->random_settings.seed, "random scenario seed")->capture_default_str();
  sub->add_option("--size", a->random_settings.size, "random scenario: cells per side")->capture_default_str();
  sub->add_option("--horizon", a->random_settings.horizon_s, "random scenario: horizon, s")->capture_default_str();
  sub->add_option("--resolution", a->random_settings.resolution,
                  "random scenario: cell size, m (0.1: the same crowd 6.25x denser)")
      ->capture_default_str();
  add_enum_option(sub, "--planner", opt->planner.algorithm, planning::kAlgorithmNames, "the search");
  add_enum_option(sub, "--heuristic", opt->planner.heuristic, planning::kHeuristicNames,
                  "the search's bound: true-distance (cost on the static map, found lazily) or octile");
  sub->add_option("--obstacles", a->obstacles,
                  "a file whose \"obstacles\" join the scenario's, e.g. RUN/perception/obstacles.json (repeatable)")
      ->allow_extra_args(false);
  sub->add_option("--steps-per-cell", opt->planner.steps_per_cell,
                  "time steps of a straight move (lattice time step = cell / lattice speed / N)")
      ->check(CLI::Range(1, 256))
      ->capture_default_str();
  sub->add_option("--out", opt->out_dir, "output folder")->capture_default_str();
  registry.add(sub, [a, opt] {
    jobs::PlanOptions o = *opt;
    if (!a->scenario.empty()) o.scenario = a->scenario;
    if (a->random >= 0) {
      o.random = a->random_settings;
      o.random->obstacles = a->random;
    }
    o.obstacle_files.assign(a->obstacles.begin(), a->obstacles.end());
    const auto r = jobs::plan(o);
    const planning::Plan& p = *r.outcome.plan;
    const double clearance = r.scenario.obstacles.empty()
                                 ? p.min_clearance_static_m
                                 : std::min(p.min_clearance_static_m, p.min_clearance_dynamic());
    std::cout << std::fixed << std::setprecision(2) << "arrival " << p.arrival_time - r.scenario.start_time
              << " s after start, length " << p.length_m << " m, " << r.outcome.expansions << " expansions, "
              << r.outcome.planning_ms << " ms, min clearance " << clearance << " m\nwrote "
              << (o.out_dir / runfolder::plan_files::kPlanCsv).string() << "\nwrote " << r.plan_json.string() << '\n';
    if (r.run_report) std::cout << "the plan joined the run's report: " << r.run_report->string() << '\n';
    return 0;
  });
}

}  // namespace nav4d::cli
