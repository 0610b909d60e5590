/// @file
/// @brief `nav4d report`: pictures and report.html from a run's outputs, without recomputing.
#pragma once

#include <filesystem>
#include <vector>

#include "nav4d/imu/pose4d.hpp"
#include "nav4d/runfolder/run_summary.hpp"

namespace nav4d::jobs {

/// Reads DIR/trajectory4d.csv and DIR/summary.json (and DIR/stereo/ previews, DIR/perception/
/// frames and a plan in DIR/plan/ when present),
/// draws DIR/pictures/*.svg (the Schlingel diagram also as .pdf and .png) and writes
/// DIR/report.html. Returns the report's path.
/// The Euclidean view's viewpoint: azimuth and elevation in degrees.
std::filesystem::path report(const std::filesystem::path& dir, double azimuth_deg = -60.0, double elevation_deg = 25.0);

/// The same from a run still in memory (`nav4d run` does not read back what it just wrote).
std::filesystem::path report(const std::filesystem::path& dir, const std::vector<imu::Pose4D>& poses,
                             const runfolder::RunSummary& summary, double azimuth_deg = -60.0,
                             double elevation_deg = 25.0);

}  // namespace nav4d::jobs
