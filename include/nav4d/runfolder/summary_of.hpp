/// @file
/// @brief The sections of a run's summary made from what the library's runs return: the
/// positioner's trajectory and counts, the visual, GNSS and indoor references.
#pragma once

#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "nav4d/geo/geoid.hpp"
#include "nav4d/gnss/gnss_inertial.hpp"
#include "nav4d/imu/positioner4d.hpp"
#include "nav4d/indoor/localiser.hpp"
#include "nav4d/runfolder/run_summary.hpp"
#include "nav4d/vio/vio.hpp"

namespace nav4d::runfolder {

/// How many samples of each stream a recording had.
struct SampleCounts {
  std::size_t imu = 0, mag = 0, truth = 0;
};
/// The summary of a positioned recording: its figures, the estimator's counts and the settings
/// (without the references, accuracy, depth, perception and timing), from what a run keeps: the
/// recording's description without its samples (RecordingSource::info), the counts, the
/// trajectory's figures and pose count.
[[nodiscard]] RunSummary summary_of(const imu::Recording& info, const SampleCounts& counts,
                                    const imu::TrajectoryFigures& figures, std::size_t poses,
                                    const imu::PositionerStats& stats, bool smoothed,
                                    const imu::PositionerSettings& settings, bool smooth);

/// summary.json's "vio"; `t0_ns` is the recording's first IMU sample (the spans are after it).
[[nodiscard]] VioInfo vio_info(const vio::VioStats& stats, std::int64_t t0_ns);

/// summary.json's "gnss": what the fusion did, and its errors against a geo-referenced truth
/// (outside the outages given to the fusion, each outage scored at its end).
[[nodiscard]] GnssInfo gnss_info(const gnss::GnssResult& g, const imu::Recording& rec, const imu::Trajectory4D& traj,
                                 WorldFrame frame, const std::vector<gnss::Outage>& outages);

/// GPS as the reference: writes the track in WGS84/ECEF (trajectory_geodetic.csv) and in the map
/// formats (track.geojson, .kml, .gpx, each named `name`) and gnss_fixes.csv into DIR; returns
/// the path of trajectory_geodetic.csv. With a geoid, the KML and GPX heights are above it.
std::filesystem::path write_gnss_files(const std::filesystem::path& dir, const std::vector<imu::Pose4D>& poses,
                                       WorldFrame frame, const gnss::GnssResult& g, const std::string& name,
                                       std::shared_ptr<const geo::GeoidGrid> geoid = nullptr);

/// Where an indoor run's floor and map came from, as summary.json names them.
struct IndoorSources {
  std::optional<std::filesystem::path> floor_dir, magmap;
  int particles = 0;  ///< the particle filter's (with a map)
};
/// summary.json's "indoor".
[[nodiscard]] IndoorInfo indoor_info(const indoor::IndoorRun& r, const IndoorSources& sources);

}  // namespace nav4d::runfolder
