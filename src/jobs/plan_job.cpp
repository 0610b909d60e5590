/// @file
/// @brief `nav4d plan`.
#include "nav4d/jobs/plan_job.hpp"

#include <iomanip>
#include <sstream>

#include "nav4d/core/atomic_file.hpp"
#include "nav4d/core/error.hpp"
#include "nav4d/core/version.hpp"
#include "nav4d/jobs/jobs.hpp"
#include "nav4d/jobs/report_job.hpp"
#include "nav4d/jobs/run_folder.hpp"
#include "nav4d/viz/pictures.hpp"
#include "nav4d/viz/report.hpp"

namespace nav4d::jobs {
namespace fs = std::filesystem;
using nlohmann::json;

PlanJobResult plan(const PlanOptions& o) {
  if (o.scenario.has_value() == o.random_obstacles.has_value()) {
    throw InvalidArgument("give either a SCENARIO file or --random N (not both)");
  }
  if (is_run_folder(o.out_dir)) {
    throw InvalidArgument(
        "--out '" + o.out_dir.string() + "' is the output folder of nav4d run (its report.html would be replaced): " +
        "write the plan to '" + (o.out_dir / run_files::kPlan).string() + "' to join the run's report");
  }
  PlanJobResult r;
  // Inside a run's folder (RUN/plan) the plan joins the run's report, found or not.
  fs::path out = fs::absolute(o.out_dir).lexically_normal();
  if (!out.has_filename()) out = out.parent_path();  // "RUN/plan/"
  const fs::path run_dir = out.parent_path();
  const bool joins_run = out.filename() == run_files::kPlan.name && is_run_folder(run_dir);
  if (o.scenario) {
    r.scenario = planning::read_scenario(*o.scenario);
  } else {
    if (*o.random_obstacles < 0)
      throw InvalidArgument("--random = " + std::to_string(*o.random_obstacles) + " must be >= 0");
    planning::RandomScenarioSettings rs;
    rs.obstacles = *o.random_obstacles;
    rs.seed = o.seed;
    rs.size = o.random_size;
    rs.horizon_s = o.random_horizon_s;
    rs.resolution = o.random_resolution_m;
    r.scenario = planning::solvable_random_scenario(rs);
  }
  // Obstacles of other files (perception's obstacles.json: what the robot saw) join the scenario's.
  for (const auto& f : o.obstacle_files) {
    auto more = planning::read_obstacles(f, r.scenario.obstacles.size());
    r.scenario.obstacles.insert(r.scenario.obstacles.end(), std::make_move_iterator(more.begin()),
                                std::make_move_iterator(more.end()));
  }
  if (!o.obstacle_files.empty()) planning::validate_read(r.scenario);  // on the start, ids given twice
  ensure_directory(o.out_dir);  // once the scenario is read or made: bad input leaves no folder
  if (!o.scenario) planning::write_scenario(o.out_dir / plan_files::kScenario, r.scenario);
  r.outcome = planning::plan(r.scenario, o.planner);
  const auto& sc = r.scenario;
  json obstacle_files = json::array();
  for (const auto& f : o.obstacle_files) obstacle_files.push_back(f.string());
  json j = {{"nav4d_version", version()},
            {"scenario", sc.source},
            {"planner", name_of(planning::kAlgorithmNames, o.planner.algorithm)},
            {"heuristic", name_of(planning::kHeuristicNames, o.planner.heuristic)},
            {"objective", name_of(planning::kObjectiveNames, sc.objective)},
            {"obstacles", sc.obstacles.size()},
            {"obstacle_files", obstacle_files},
            {"map", {{"width", sc.map.width}, {"height", sc.map.height}, {"resolution_m", sc.map.resolution}}},
            {"found", r.outcome.plan.has_value()},
            {"expansions", r.outcome.expansions},
            {"planning_ms", r.outcome.planning_ms}};
  r.plan_json = o.out_dir / plan_files::kPlanJson;
  if (!r.outcome.plan) {
    j["reason"] = planning::to_string(r.outcome.reason);
    j["message"] = r.outcome.message;
    write_json(r.plan_json, j);
    r.summary = j;
    if (joins_run) r.run_report = report(run_dir);
    throw NoResult("no path: " + planning::to_string(r.outcome.reason) + ": " + r.outcome.message);
  }
  const auto& p = *r.outcome.plan;
  json clear = json::object();
  for (std::size_t i = 0; i < sc.obstacles.size(); ++i) {
    const std::string& id = sc.obstacles[i].id;
    clear[id.empty() ? "obstacle" + std::to_string(i) : id] = p.min_clearance_m[i];
  }
  j["arrival_time_s"] = p.arrival_time;
  j["travel_time_s"] = p.arrival_time - sc.start_time;
  j["lattice_arrival_time_s"] = p.lattice_arrival_time;
  j["length_m"] = p.length_m;
  j["energy"] = p.energy;
  j["energy_definition"] = "length_m + idle_weight * travel_time_s";
  j["idle_weight"] = sc.idle_weight;
  j["max_speed_mps"] = p.max_speed;
  j["max_accel_mps2"] = p.max_accel;
  j["limits"] = {{"max_speed_mps", sc.robot.max_speed}, {"max_accel_mps2", sc.robot.max_accel}};
  j["safety_distance_m"] = sc.safety_m;
  j["margin_m"] = p.margin_m;
  j["attempts"] = p.attempts;
  j["min_clearance_static_m"] = p.min_clearance_static_m;
  j["min_clearance_dynamic_m"] = sc.obstacles.empty() ? json(nullptr) : json(p.min_clearance_dynamic());
  j["min_clearance_m"] = clear;
  j["c_mps"] = sc.c;
  write_file_atomically(o.out_dir / plan_files::kPlanCsv, [&](std::ostream& os) {
    os << "# nav4d plan: t [s], zeta = c t [m] (c = " << sc.c << " m/s), x [m], y [m], speed [m/s]\n";
    os << "t,zeta,x,y,speed\n" << std::setprecision(10);
    for (const auto& s : p.trajectory)
      os << s.t << ',' << sc.c * s.t << ',' << s.p.x() << ',' << s.p.y() << ',' << s.v.norm() << '\n';
  });
  // Pictures and a report of the plan (timeline marker on the robot).
  std::vector<std::size_t> samples;
  const std::size_t n = p.trajectory.size();
  for (std::size_t k = 0; k < std::min<std::size_t>(n, 300); ++k)
    samples.push_back(k * (n - 1) / std::max<std::size_t>(1, std::min<std::size_t>(n, 300) - 1));
  viz::ReportInput rep;
  rep.title = "nav4d plan: " + sc.source;
  rep.pictures = viz::draw_plan(sc, p, samples, o.out_dir / plan_files::kPlanXy, o.out_dir / plan_files::kPlanXt);
  for (std::size_t i : samples) {
    rep.times.push_back(p.trajectory[i].t - sc.start_time);
    rep.positions.emplace_back(p.trajectory[i].p.x(), p.trajectory[i].p.y(), p.trajectory[i].t - sc.start_time);
  }
  const auto figure = [](double v, int precision, const char* unit) {
    std::ostringstream os;
    os.precision(precision);
    os << v << unit;
    return os.str();
  };
  rep.figures = {{"duration", figure(p.arrival_time - sc.start_time, 5, " s")},
                 {"distance", figure(p.length_m, 4, " m")},
                 {"top speed", figure(p.max_speed, 4, " m/s")}};
  viz::write_report(o.out_dir / plan_files::kReport, rep);
  j["files"] = json::array();
  for (const RunFile& f :
       {plan_files::kPlanCsv, plan_files::kPlanJson, plan_files::kPlanXy, plan_files::kPlanXt, plan_files::kReport})
    j["files"].push_back(f.name);
  write_json(r.plan_json, j);
  r.summary = j;
  if (joins_run) r.run_report = report(run_dir);
  return r;
}

}  // namespace nav4d::jobs
