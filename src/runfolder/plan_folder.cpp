/// @file
/// @brief A plan's output folder: plan.json's figures, plan.csv, the pictures and the report.
#include "nav4d/runfolder/plan_folder.hpp"

#include <algorithm>
#include <iomanip>

#include "nav4d/core/atomic_file.hpp"
#include "nav4d/core/version.hpp"
#include "nav4d/runfolder/layout.hpp"
#include "nav4d/runfolder/report_contents.hpp"
#include "nav4d/viz/pictures.hpp"
#include "nav4d/viz/report.hpp"

namespace nav4d::runfolder {
namespace fs = std::filesystem;
using nlohmann::json;

json plan_summary(const planning::Scenario& scenario, const planning::PlannerSettings& settings,
                  const planning::PlanOutcome& outcome, const std::vector<fs::path>& obstacle_files) {
  const auto& sc = scenario;
  json files = json::array();
  for (const auto& f : obstacle_files) files.push_back(f.string());
  json j = {{"nav4d_version", version()},
            {"scenario", sc.source},
            {"planner", name_of(planning::kAlgorithmNames, settings.algorithm)},
            {"heuristic", name_of(planning::kHeuristicNames, settings.heuristic)},
            {"objective", name_of(planning::kObjectiveNames, sc.objective)},
            {"obstacles", sc.obstacles.size()},
            {"obstacle_files", files},
            {"map", {{"width", sc.map.width}, {"height", sc.map.height}, {"resolution_m", sc.map.resolution}}},
            {"found", outcome.plan.has_value()},
            {"expansions", outcome.expansions},
            {"planning_ms", outcome.planning_ms}};
  if (!outcome.plan) {
    j["reason"] = planning::to_string(outcome.reason);
    j["message"] = outcome.message;
    return j;
  }
  const planning::Plan& plan = *outcome.plan;
  const auto& p = plan;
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
  return j;
}

json write_plan_files(const fs::path& dir, const planning::Scenario& scenario, const planning::Plan& plan) {
  const auto& sc = scenario;
  const auto& p = plan;
  write_file_atomically(dir / plan_files::kPlanCsv, [&](std::ostream& os) {
    os << "# nav4d plan: t [s], zeta = c t [m] (c = " << sc.c << " m/s), x [m], y [m], speed [m/s]\n";
    os << "t,zeta,x,y,speed\n";
    // Times (and zeta) to the microsecond whatever the clock's origin: a Unix start_time of 1.7e9 s
    // with 10 significant digits would give many rows one time.
    for (const auto& s : p.trajectory) {
      os << std::fixed << std::setprecision(6) << s.t << ',' << sc.c * s.t << ',' << std::defaultfloat
         << std::setprecision(10) << s.p.x() << ',' << s.p.y() << ',' << s.v.norm() << '\n';
    }
  });
  // Pictures and a report of the plan (timeline marker on the robot).
  std::vector<std::size_t> samples;
  const std::size_t n = p.trajectory.size();
  for (std::size_t k = 0; k < std::min<std::size_t>(n, 300); ++k)
    samples.push_back(k * (n - 1) / std::max<std::size_t>(1, std::min<std::size_t>(n, 300) - 1));
  viz::ReportInput rep;
  rep.title = "nav4d plan: " + sc.source;
  rep.pictures = viz::draw_plan(sc, p, samples, dir / plan_files::kPlanXy, dir / plan_files::kPlanXt);
  for (std::size_t i : samples) {
    rep.times.push_back(p.trajectory[i].t - sc.start_time);
    rep.positions.emplace_back(p.trajectory[i].p.x(), p.trajectory[i].p.y(), p.trajectory[i].t - sc.start_time);
  }
  rep.figures = {{"duration", figure(p.arrival_time - sc.start_time, 5, " s")},
                 {"distance", figure(p.length_m, 4, " m")},
                 {"top speed", figure(p.max_speed, 4, " m/s")}};
  viz::write_report(dir / plan_files::kReport, rep);
  json files = json::array();
  for (const RunFile& f :
       {plan_files::kPlanCsv, plan_files::kPlanJson, plan_files::kPlanXy, plan_files::kPlanXt, plan_files::kReport})
    files.push_back(f.name);
  return files;
}

}  // namespace nav4d::runfolder
