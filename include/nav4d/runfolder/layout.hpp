/// @file
/// @brief The run folder's contract: every file `nav4d run` writes and `nav4d report` and `nav4d
/// plan --out RUN/plan` read, named once with the caption the report gives it (docs/formats.md).
#pragma once

#include <filesystem>
#include <string_view>

namespace nav4d::runfolder {

/// One file or folder of an output folder: its name there and what the report calls it.
struct RunFile {
  std::string_view name;
  std::string_view caption;
};

/// The files of a run's output folder (`nav4d run --out DIR`).
namespace run_files {
inline constexpr RunFile kTrajectoryTum{"trajectory.tum", "SE(3) trajectory (TUM)"};
inline constexpr RunFile kTrajectory4d{"trajectory4d.csv", "10-DoF space-time trajectory"};
inline constexpr RunFile kSummary{"summary.json", "figures of the run"};
inline constexpr RunFile kGroundTruthTum{"groundtruth.tum", "the reference in the output frame (TUM)"};
inline constexpr RunFile kLandmarks{"landmarks.ply", "visual fixed points (world frame)"};
inline constexpr RunFile kGeodetic{"trajectory_geodetic.csv", "the trajectory in WGS84 and ECEF"};
inline constexpr RunFile kTrackGeojson{"track.geojson", "the track (GeoJSON)"};
inline constexpr RunFile kTrackKml{"track.kml", "the track (KML)"};
inline constexpr RunFile kTrackGpx{"track.gpx", "the track (GPX)"};
inline constexpr RunFile kGnssFixes{"gnss_fixes.csv", "the GNSS fixes in the run's frame"};
inline constexpr RunFile kReport{"report.html", "the run's report"};
inline constexpr RunFile kPictures{"pictures", "the run's pictures"};
inline constexpr RunFile kStereo{"stereo", "depth of the built-in input's stereo pair"};
inline constexpr RunFile kPerception{"perception", "perception over time"};
/// Where a plan joins the run's report (`nav4d plan ... --out RUN/plan`).
inline constexpr RunFile kPlan{"plan", "a plan joined to the run"};
}  // namespace run_files

/// The files of pictures/.
namespace picture_files {
inline constexpr RunFile kSchlingelSvg{"schlingel.svg", "Schlingel diagram"};
inline constexpr RunFile kSchlingelPdf{"schlingel.pdf", "Schlingel diagram"};
inline constexpr RunFile kSchlingelPng{"schlingel.png", "Schlingel diagram"};
inline constexpr RunFile kEuclidean{"euclidean.svg", "trajectory, oblique view"};
inline constexpr RunFile kTop{"top.svg", "trajectory, top view"};
inline constexpr RunFile kSide{"side.svg", "trajectory, side view"};
inline constexpr RunFile kTimeSeries{"timeseries.svg", "time series"};
inline constexpr RunFile kGnss{"gnss.svg", "GPS: the fused track over the fixes"};
inline constexpr RunFile kMagmap{"magmap.png",
                                 "magnetic map: the field over the floor, the run's track (red) and waypoints"};
}  // namespace picture_files

/// The files of a stereo output folder (`nav4d stereo --out DIR`, each frame of a dataset, and a
/// run's stereo/).
namespace stereo_files {
inline constexpr RunFile kDisparityPfm{"disparity.pfm", "disparity [px] (PFM)"};
inline constexpr RunFile kDisparityPng{"disparity.png", "disparity [px]"};
inline constexpr RunFile kDepthPng{"depth.png", "depth [mm] (16-bit PNG)"};
inline constexpr RunFile kDepthPreview{"depth_preview.png", "depth [m]"};
inline constexpr RunFile kCloud{"cloud.ply", "point cloud (camera frame)"};
inline constexpr RunFile kLeft{"left.png", "left image (rectified)"};
inline constexpr RunFile kRight{"right.png", "right image (rectified)"};
inline constexpr RunFile kDepthTruth{"depth_truth.png", "true depth [mm] (16-bit PNG)"};
inline constexpr RunFile kSummary{"summary.json", "figures of the matching"};
inline constexpr RunFile kFrames{"frames", "one folder per matched pair"};
}  // namespace stereo_files

/// The files of a run's perception/ folder.
namespace perception_files {
inline constexpr RunFile kFramesJson{"frames.json", "the frames with pictures"};
inline constexpr RunFile kFrames{"frames", "one folder per frame with pictures"};
inline constexpr RunFile kMap4d{"map4d.ply", "world-frame 4D point cloud"};
inline constexpr RunFile kObstacles{"obstacles.json", "moving regions as obstacles of a plan"};
inline constexpr RunFile kRegions{"regions.json", "every moving region of every frame"};
// Per frame (frames/<k>/):
inline constexpr RunFile kLeft{"left.png", "left image"};
inline constexpr RunFile kDepth{"depth.png", "depth [m]"};
inline constexpr RunFile kPredictedDepth{"predicted_depth.png", "depth predicted from the previous frame [m]"};
inline constexpr RunFile kResidual{"residual.png", "dynamic depth map: measured - predicted depth"};
inline constexpr RunFile kMovingMask{"moving_mask.png", "moving regions"};
inline constexpr RunFile kSensorMap{"sensor_map.png", "sensor map: change relative to the sensor"};
inline constexpr RunFile kSensorMapUnexplained{"sensor_map_unexplained.png",
                                               "sensor map: change not explained by ego-motion"};
}  // namespace perception_files

/// The files of a plan's output folder (`nav4d plan --out DIR`).
namespace plan_files {
inline constexpr RunFile kPlanJson{"plan.json", "figures of the plan"};
inline constexpr RunFile kPlanCsv{"plan.csv", "the planned trajectory"};
inline constexpr RunFile kPlanXy{"plan_xy.svg", "the plan among the moving obstacles (x-y, time as colour)"};
inline constexpr RunFile kPlanXt{"plan_xt.svg", "world lines: x-t and y-t with the obstacles' tubes"};
inline constexpr RunFile kScenario{"scenario.json", "the random scenario planned in"};
inline constexpr RunFile kReport{"report.html", "the plan's report"};
}  // namespace plan_files

/// A file of an output folder.
[[nodiscard]] inline std::filesystem::path operator/(const std::filesystem::path& dir, const RunFile& file) {
  return dir / std::filesystem::path(file.name);
}

/// Is DIR the output folder of `nav4d run` (it holds trajectory4d.csv)?
[[nodiscard]] inline bool is_run_folder(const std::filesystem::path& dir) {
  return std::filesystem::exists(dir / run_files::kTrajectory4d);
}

}  // namespace nav4d::runfolder
