/// @file
/// @brief A plan's output folder (`nav4d plan --out DIR`, docs/formats.md): plan.json's figures,
/// and plan.csv, the pictures and report.html of a plan found.
#pragma once

#include <filesystem>
#include <vector>

#include <nlohmann/json.hpp>

#include "nav4d/planning/planner.hpp"
#include "nav4d/planning/scenario.hpp"

namespace nav4d::runfolder {

/// plan.json's figures of an outcome (without "files"): the scenario, the planner, the search;
/// for a plan found its times, length, energy, limits and clearances; otherwise the reason.
[[nodiscard]] nlohmann::json plan_summary(const planning::Scenario& scenario, const planning::PlannerSettings& settings,
                                          const planning::PlanOutcome& outcome,
                                          const std::vector<std::filesystem::path>& obstacle_files);

/// Writes DIR/plan.csv (t, zeta = c t, x, y, speed), the two plan pictures and DIR/report.html;
/// returns plan.json's "files".
nlohmann::json write_plan_files(const std::filesystem::path& dir, const planning::Scenario& scenario,
                                const planning::Plan& plan);

}  // namespace nav4d::runfolder
