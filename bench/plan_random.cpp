/// @file
/// @brief SIPP against plain space-time A* on random scenarios (256x256 cells, 100 moving
/// obstacles, 300 s horizon by default): planning time, expansions, their ratio, arrival times
/// (must agree: same lattice) and the minimum clearance of every plan.
/// Usage: plan_random [--seeds N] [--repeat N] [--obstacles N] [--size N] [--resolution M] [--steps-per-cell N]
/// [--no-astar]
///        [--heuristic true-distance|octile]  (the same heuristic for both planners) [--cold]
/// --cold: also the cold figure: `nav4d plan --random` on each seed's scenario as a user calls it,
/// a fresh process per seed (plan.json's planning_ms, and the process's wall time with its
/// pictures and report). NAV4D_CLI overrides the nav4d executable.
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "cold_calls.hpp"
#include "nav4d/core/memory.hpp"
#include "nav4d/core/statistics.hpp"
#include "nav4d/planning/planner.hpp"

using namespace nav4d;

namespace {
double median(const std::vector<double>& v) { return nav4d::median(v).value_or(0.0); }
}  // namespace

static int run(int argc, char** argv) {
  int seeds = 50, obstacles = 100, size = 256, spc = nav4d::planning::PlannerSettings{}.steps_per_cell, repeat = 1;
  double resolution = 0.25;
  bool astar = true, cold = false;
  planning::Heuristic heuristic = planning::Heuristic::kTrueDistance;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&] { return i + 1 < argc ? std::atoi(argv[++i]) : 0; };
    if (a == "--seeds")
      seeds = next();
    else if (a == "--repeat")
      repeat = std::max(1, next());
    else if (a == "--obstacles")
      obstacles = next();
    else if (a == "--size")
      size = next();
    else if (a == "--steps-per-cell")
      spc = next();
    else if (a == "--no-astar")
      astar = false;
    else if (a == "--cold")
      cold = true;
    else if (a == "--heuristic" && i + 1 < argc) {
      const std::string v = argv[++i];
      if (v != "true-distance" && v != "octile") {
        std::fprintf(stderr, "--heuristic must be true-distance or octile, got '%s'\n", v.c_str());
        return 2;
      }
      heuristic = v == "octile" ? planning::Heuristic::kOctile : planning::Heuristic::kTrueDistance;
    } else if (a == "--resolution" && i + 1 < argc)
      resolution = std::atof(argv[++i]);
  }
  std::printf("%5s %9s %10s %10s %12s %10s %8s %10s %8s %10s %9s\n", "seed", "sipp_ms", "sipp_exp", "astar_ms",
              "astar_exp", "ratio", "arr_s", "arr_astar", "delay_s", "clear_m", "safety");
  std::vector<double> t_cold, t_cold_wall;
  std::vector<double> t_sipp, t_astar, e_ratio, e_sipp, e_astar, s_sipp, s_astar, delays;
  int mismatches = 0, unsafe = 0, repaired_differently = 0;
  double steps_per_s = 0;  // of the lattice (the same for every seed)
  for (int seed = 1; seed <= seeds; ++seed) {
    planning::RandomScenarioSettings rs;
    rs.size = size;
    rs.obstacles = obstacles;
    rs.resolution = resolution;
    rs.seed = static_cast<std::uint64_t>(seed);
    const planning::Scenario sc = planning::solvable_random_scenario(rs);
    planning::PlannerSettings ps;
    ps.steps_per_cell = spc;
    ps.heuristic = heuristic;
    steps_per_s = spc * ps.lattice_speed_fraction * sc.robot.max_speed / sc.map.resolution;
    // Best of `repeat` runs (the planner is deterministic; only the time varies).
    auto best_of = [&](const planning::PlannerSettings& settings) {
      auto best = planning::plan(sc, settings);
      for (int r = 1; r < repeat; ++r) {
        auto again = planning::plan(sc, settings);
        if (again.planning_ms < best.planning_ms) best = std::move(again);
      }
      return best;
    };
    const auto s = best_of(ps);
    if (!s.plan) continue;
    if (cold) {
      const auto out = std::filesystem::temp_directory_path() / "nav4d_plan_cold";
      std::filesystem::remove_all(out);
      const auto wall = bench::run_process(
          bench::quoted(bench::nav4d_cli()) + " plan --random " + std::to_string(obstacles) + " --seed " +
          std::to_string(seed) + " --size " + std::to_string(size) + " --resolution " + std::to_string(resolution) +
          " --steps-per-cell " + std::to_string(spc) + " --heuristic " +
          (heuristic == planning::Heuristic::kOctile ? "octile" : "true-distance") + " --out " + bench::quoted(out));
      const auto ms = bench::json_number(out / "plan.json", "planning_ms");
      if (!wall || !ms) return 1;
      t_cold.push_back(*ms);
      t_cold_wall.push_back(*wall);
      std::filesystem::remove_all(out);
    }
    // The delay the moving obstacles force: arrival against the same lattice without them. A*
    // expands a cell at every step of its slack (up to this delay), SIPP once per safe interval,
    // so the expansion ratio follows this delay in steps.
    planning::Scenario free_sc = sc;
    free_sc.obstacles.clear();
    const auto free_plan = planning::plan(free_sc, ps);
    const double delay = free_plan.plan ? s.plan->lattice_arrival_time - free_plan.plan->lattice_arrival_time : 0.0;
    delays.push_back(delay);
    const double clear = std::min(s.plan->min_clearance_static_m, s.plan->min_clearance_dynamic());
    if (clear < sc.safety_m) ++unsafe;
    t_sipp.push_back(s.planning_ms);
    s_sipp.push_back(s.plan->search_ms);
    e_sipp.push_back(static_cast<double>(s.expansions));
    double a_ms = 0, a_arr = 0;
    std::size_t a_exp = 0;
    if (astar) {
      ps.algorithm = planning::Algorithm::kAstar;
      const auto a = best_of(ps);
      a_ms = a.planning_ms;
      a_exp = a.expansions;
      if (a.plan) {
        a_arr = a.plan->lattice_arrival_time;
        // The oracle comparison holds on one lattice: the same inflation margin (attempt).
        if (a.plan->attempts != s.plan->attempts)
          ++repaired_differently;
        else if (std::abs(a_arr - s.plan->lattice_arrival_time) > 1e-6)
          ++mismatches;
      }
      t_astar.push_back(a_ms);
      if (a.plan) s_astar.push_back(a.plan->search_ms);
      e_astar.push_back(static_cast<double>(a_exp));
      e_ratio.push_back(static_cast<double>(a_exp) / static_cast<double>(std::max<std::size_t>(1, s.expansions)));
    }
    std::printf("%5d %9.2f %10zu %10.1f %12zu %10.1f %8.2f %10.2f %8.2f %10.3f %9.2f\n", seed, s.planning_ms,
                s.expansions, a_ms, a_exp, e_ratio.empty() ? 0.0 : e_ratio.back(), s.plan->lattice_arrival_time, a_arr,
                delay, clear, sc.safety_m);
    std::fflush(stdout);
  }
  std::printf(
      "\nscenarios %zu (%d cells of %.2f m, %d obstacles, %d steps per cell): SIPP median %.2f ms (search alone %.2f "
      "ms), median %.0f expansions",
      t_sipp.size(), size, resolution, obstacles, spc, median(t_sipp), median(s_sipp), median(e_sipp));
  if (astar) {
    std::printf(
        "; A* median %.1f ms (search alone %.1f ms), median %.0f expansions; median expansion ratio %.1fx (min %.1fx); "
        "arrival mismatches on the same lattice %d (plans accepted after different repairs: %d)",
        median(t_astar), median(s_astar), median(e_astar), median(e_ratio),
        *std::min_element(e_ratio.begin(), e_ratio.end()), mismatches, repaired_differently);
  }
  std::printf(
      "; median delay by the moving obstacles %.1f s (%.0f lattice steps); plans below the safety distance: %d\n",
      median(delays), median(delays) * steps_per_s, unsafe);
  if (cold) {
    std::printf(
        "cold: `nav4d plan --random %d` per seed, a fresh process each: planning_ms median %.2f ms (max %.2f), "
        "process wall median %.0f ms (%s)\n",
        obstacles, median(t_cold), t_cold.empty() ? 0.0 : *std::max_element(t_cold.begin(), t_cold.end()),
        median(t_cold_wall), bench::nav4d_cli().c_str());
  }
  return 0;
}

int main(int argc, char** argv) {
  nav4d::keep_freed_memory();  // as the nav4d tool does
  try {
    return run(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "plan_random: %s\n", e.what());
    return 1;
  }
}
