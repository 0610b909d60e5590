/// @file
/// @brief `nav4d plan`.
#include "nav4d/jobs/plan_job.hpp"

#include "nav4d/core/atomic_file.hpp"
#include "nav4d/core/error.hpp"
#include "nav4d/jobs/jobs.hpp"
#include "nav4d/jobs/report_job.hpp"
#include "nav4d/runfolder/layout.hpp"
#include "nav4d/runfolder/plan_folder.hpp"

namespace nav4d::jobs {
namespace fs = std::filesystem;
using nlohmann::json;
namespace run_files = runfolder::run_files;
namespace plan_files = runfolder::plan_files;
using runfolder::is_run_folder;

PlanJobResult plan(const PlanOptions& o) {
  if (o.scenario.has_value() == o.random.has_value()) {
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
    if (o.random->obstacles < 0)
      throw InvalidArgument("--random = " + std::to_string(o.random->obstacles) + " must be >= 0");
    r.scenario = planning::solvable_random_scenario(*o.random);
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
  json j = runfolder::plan_summary(r.scenario, o.planner, r.outcome, o.obstacle_files);
  r.plan_json = o.out_dir / plan_files::kPlanJson;
  if (!r.outcome.plan) {
    write_json(r.plan_json, j);
    r.summary = j;
    if (joins_run) r.run_report = report(run_dir);
    throw NoResult("no path: " + planning::to_string(r.outcome.reason) + ": " + r.outcome.message);
  }
  j["files"] = runfolder::write_plan_files(o.out_dir, r.scenario, *r.outcome.plan);
  write_json(r.plan_json, j);
  r.summary = j;
  if (joins_run) r.run_report = report(run_dir);
  return r;
}

}  // namespace nav4d::jobs
