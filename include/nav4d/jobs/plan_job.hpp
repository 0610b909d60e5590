/// @file
/// @brief `nav4d plan` as a library call.
#pragma once

#include <filesystem>
#include <optional>
#include <vector>

#include <nlohmann/json.hpp>

#include "nav4d/planning/planner.hpp"
#include "nav4d/planning/scenario.hpp"

namespace nav4d::jobs {

struct PlanOptions {
  std::optional<std::filesystem::path> scenario;           ///< scenario JSON, or ...
  std::optional<planning::RandomScenarioSettings> random;  ///< ... a random solvable scenario
  /// Files whose "obstacles" join the scenario's (perception's obstacles.json: plan among what the
  /// robot saw), in the scenario's world frame and clock; a random scenario gets them after its
  /// solvability check (and DIR/scenario.json includes them).
  std::vector<std::filesystem::path> obstacle_files;
  std::filesystem::path out_dir = "nav4d-plan";
  planning::PlannerSettings planner;
};

struct PlanJobResult {
  planning::Scenario scenario;
  planning::PlanOutcome outcome;
  nlohmann::json summary;
  std::filesystem::path plan_json;
  std::optional<std::filesystem::path> run_report;  ///< the run's report.html the plan joined (out = RUN/plan)
};

/// Plans; writes DIR/plan.csv, DIR/plan.json, the pictures, DIR/report.html (and
/// DIR/scenario.json for a random scenario). A scenario without a path writes plan.json with the
/// reason and throws NoResult. DIR = RUN/plan inside the output folder of `nav4d run`: the run's
/// report is written again with the plan (or its reason); DIR = RUN itself is refused
/// (InvalidArgument), as the plan's report would replace the run's.
[[nodiscard]] PlanJobResult plan(const PlanOptions& options);

}  // namespace nav4d::jobs
