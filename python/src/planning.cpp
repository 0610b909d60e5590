/// @file
/// @brief nav4d.planning: scenarios from dicts or files, space-time plans as arrays.
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include "bindings.hpp"
#include "nav4d/planning/planner.hpp"
#include "nav4d/planning/scenario.hpp"

namespace nav4d::python {

namespace {

using planning::Plan;
using planning::Scenario;

constexpr const char* kPlannerKeys =
    "algorithm, heuristic, lattice_speed_fraction, steps_per_cell, margin_m, repairs, max_expansions, sample_dt";

planning::PlannerSettings planner_settings(py::dict& k) {
  planning::PlannerSettings s;
  take_enum(k, "algorithm", planning::kAlgorithmNames, s.algorithm);
  take_enum(k, "heuristic", planning::kHeuristicNames, s.heuristic);
  if (const auto v = take<double>(k, "lattice_speed_fraction")) s.lattice_speed_fraction = *v;
  if (const auto v = take<int>(k, "steps_per_cell")) s.steps_per_cell = *v;
  if (const auto v = take<double>(k, "margin_m")) s.margin_m = *v;
  if (const auto v = take<int>(k, "repairs")) s.repairs = *v;
  if (const auto v = take<std::size_t>(k, "max_expansions")) s.max_expansions = *v;
  if (const auto v = take<double>(k, "sample_dt")) s.sample_dt = *v;
  s.validate();
  return s;
}

py::array trajectory_array(const Plan& p) {
  const auto n = static_cast<py::ssize_t>(p.trajectory.size());
  py::array_t<double> a({n, py::ssize_t{5}});
  auto v = a.mutable_unchecked<2>();
  for (py::ssize_t i = 0; i < n; ++i) {
    const auto& s = p.trajectory[static_cast<std::size_t>(i)];
    v(i, 0) = s.t;
    v(i, 1) = s.p.x();
    v(i, 2) = s.p.y();
    v(i, 3) = s.v.x();
    v(i, 4) = s.v.y();
  }
  return a;
}

py::array lattice_array(const Plan& p) {
  const auto n = static_cast<py::ssize_t>(p.lattice.size());
  py::array_t<double> a({n, py::ssize_t{3}});
  auto v = a.mutable_unchecked<2>();
  for (py::ssize_t i = 0; i < n; ++i) {
    for (int k = 0; k < 3; ++k) v(i, k) = p.lattice[static_cast<std::size_t>(i)][k];
  }
  return a;
}

}  // namespace

void bind_planning(py::module_& m) {
  py::class_<Scenario>(m, "Scenario",
                       "A navigation problem in space-time: occupancy grid, robot limits, start and goal, moving "
                       "circular obstacles (docs/planning.md).")
      .def_readonly("source", &Scenario::source)
      .def_property_readonly("start", [](const Scenario& s) { return py::make_tuple(s.start.x(), s.start.y()); })
      .def_property_readonly("goal", [](const Scenario& s) { return py::make_tuple(s.goal.x(), s.goal.y()); })
      .def_readonly("c", &Scenario::c, "speed of light for zeta = c t, m/s")
      .def_readonly("horizon_s", &Scenario::horizon_s)
      .def_property_readonly(
          "map_size", [](const Scenario& s) { return py::make_tuple(s.map.width, s.map.height, s.map.resolution); },
          "(width, height, resolution in m)")
      .def_property_readonly("obstacle_count", [](const Scenario& s) { return s.obstacles.size(); })
      .def(
          "obstacle_positions",
          [](const Scenario& s, double t) {
            py::array_t<double> a({static_cast<py::ssize_t>(s.obstacles.size()), py::ssize_t{2}});
            auto v = a.mutable_unchecked<2>();
            for (std::size_t i = 0; i < s.obstacles.size(); ++i) {
              const Eigen::Vector2d p = s.obstacles[i].position(t);
              v(static_cast<py::ssize_t>(i), 0) = p.x();
              v(static_cast<py::ssize_t>(i), 1) = p.y();
            }
            return a;
          },
          py::arg("t"), "The obstacles' centres at time t, (M, 2).")
      .def(
          "write", [](const Scenario& s, const std::filesystem::path& f) { planning::write_scenario(f, s); },
          py::arg("file"), "Writes the scenario as JSON with an inline grid, atomically.");

  m.def(
      "scenario_from_dict",
      [](const py::dict& d, const std::filesystem::path& base_dir) {
        const std::string text = py::str(py::module_::import("json").attr("dumps")(d));
        return planning::parse_scenario(text, "scenario dict", base_dir);
      },
      py::arg("scenario"), py::arg("base_dir") = ".",
      "A scenario from a dict in the JSON format of docs/planning.md (map paths relative to base_dir). A misspelt "
      "or unknown key raises ParseError naming it.");
  m.def("read_scenario", &planning::read_scenario, py::arg("file"), "Reads a scenario JSON file.");
  m.def(
      "random_scenario",
      [](int size, double resolution, int obstacles, double horizon_s, std::uint64_t seed, double static_fill,
         bool solvable) {
        planning::RandomScenarioSettings r{size, resolution, obstacles, horizon_s, seed, static_fill};
        py::gil_scoped_release release;
        return solvable ? planning::solvable_random_scenario(r) : planning::random_scenario(r);
      },
      py::kw_only(), py::arg("size") = 256, py::arg("resolution") = 0.25, py::arg("obstacles") = 100,
      py::arg("horizon_s") = 300.0, py::arg("seed") = 1, py::arg("static_fill") = 0.08, py::arg("solvable") = true,
      "A random scenario (static rectangles, obstacles crossing at 0.2..0.8 m/s); solvable: one SIPP solves (the "
      "scenario of nav4d plan --random).");
  const std::string plan_doc =
      std::string(
          "Plans a scenario: a dict with trajectory (N, 5: t, x, y, vx, vy; acceleration-limited, ends at rest at the "
          "goal), lattice (M, 3: t, x, y), arrival_time, length_m, energy, clearances and timings. Never a plan that "
          "failed the continuous-time check; no path raises NoResult with the reason. Settings as keywords: ") +
      kPlannerKeys + ".";
  m.def(
      "plan",
      [](const Scenario& s, py::kwargs kwargs) {
        py::dict k(kwargs);
        const planning::PlannerSettings ps = planner_settings(k);
        reject_unknown(k, "plan()", kPlannerKeys);
        planning::PlanOutcome out;
        {
          py::gil_scoped_release release;
          out = planning::plan(s, ps);
        }
        if (!out.plan) throw NoResult("no plan (" + planning::to_string(out.reason) + "): " + out.message);
        const Plan& p = *out.plan;
        py::dict d;
        d["trajectory"] = trajectory_array(p);
        d["lattice"] = lattice_array(p);
        d["arrival_time"] = p.arrival_time;
        d["lattice_arrival_time"] = p.lattice_arrival_time;
        d["length_m"] = p.length_m;
        d["energy"] = p.energy;
        d["expansions"] = p.expansions;
        d["planning_ms"] = p.planning_ms;
        d["search_ms"] = p.search_ms;
        d["margin_m"] = p.margin_m;
        d["attempts"] = p.attempts;
        d["max_speed"] = p.max_speed;
        d["max_accel"] = p.max_accel;
        d["min_clearance_static_m"] = p.min_clearance_static_m;
        d["min_clearance_dynamic_m"] = p.min_clearance_dynamic();
        return d;
      },
      py::arg("scenario"), plan_doc.c_str());
}

}  // namespace nav4d::python
