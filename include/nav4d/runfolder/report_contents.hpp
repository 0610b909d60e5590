/// @file
/// @brief What a run's report shows, from its folder: the key figures (the run's, and a plan's
/// joined in DIR/plan/) and the pictures (drawn into DIR/pictures/), the depth previews of
/// DIR/stereo/ and the perception frames of DIR/perception/ on the timeline.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "nav4d/imu/pose4d.hpp"
#include "nav4d/runfolder/run_summary.hpp"
#include "nav4d/viz/report.hpp"

namespace nav4d::runfolder {

/// A figure as a report shows it: `precision` significant digits, then the unit.
[[nodiscard]] std::string figure(double v, int precision, const std::string& unit = "");

/// Draws DIR/pictures/ (the Schlingel diagram as SVG, PDF and PNG; the Euclidean views with the
/// oblique one from azimuth and elevation in degrees; the time series; the GNSS track when the
/// run has gnss_fixes.csv) and gathers the report's figures and sections. `poses` has >= 2.
[[nodiscard]] viz::ReportInput report_input(const std::filesystem::path& dir, const std::vector<imu::Pose4D>& poses,
                                            const RunSummary& summary, double azimuth_deg, double elevation_deg);

}  // namespace nav4d::runfolder
