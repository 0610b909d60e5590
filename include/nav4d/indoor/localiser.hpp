/// @file
/// @brief Localisation on a floor (docs/indoor.md): a particle filter with PDR steps as its motion,
/// the magnetic map as its likelihood and the floor's walkable area as a constraint; the indoor
/// trajectory at every IMU sample and its errors at the waypoints.
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "nav4d/imu/positioner4d.hpp"
#include "nav4d/indoor/magnetic_map.hpp"
#include "nav4d/indoor/pdr.hpp"

namespace nav4d::indoor {

struct LocaliseSettings {
  int particles = 2000;
  std::uint64_t seed = 1;
  double start_sigma_m = 1.0;             ///< spread around the start (the first waypoint)
  double start_heading_sigma_deg = 10.0;  ///< spread of the heading offset at the start
  double heading_walk_deg = 1.0;          ///< heading offset random walk per step
  double length_sigma = 0.10;             ///< per-particle step-length scale spread (fraction)
  double step_noise_m = 0.15;             ///< position noise per step
  double field_sigma_ut = 6.0;            ///< measurement noise of a step's mean field, per component
  double field_offset_sigma_ut = 3.5;     ///< prior spread of a walk's field offset from the map
  /// Exponent of each step's field likelihood (< 1: successive steps' errors are correlated).
  double field_weight = 0.1;
  double field_nu = 3.0;           ///< degrees of freedom of the field's Student-t likelihood
  double off_floor_weight = 0.05;  ///< likelihood factor of a particle outside the walkable area
  /// Also the smoothed track (IndoorTrack::smoothed): the final particles' ancestral paths.
  bool smooth = false;
  void validate() const;
};

/// Where the walk starts on the floor and how the start was chosen.
struct IndoorStart {
  Eigen::Vector2d p = Eigen::Vector2d::Zero();
  std::int64_t t_ns = 0;
  std::string source;  ///< "first waypoint"
};

struct IndoorTrack {
  std::vector<Eigen::Vector2d> at_steps;  ///< position after each step (causal: from the steps so far)
  std::vector<Eigen::Vector2d> smoothed;  ///< with settings.smooth: from the whole walk
  std::size_t steps_with_data = 0;        ///< steps whose estimate lay where the map has data
  std::size_t resamples = 0;
  std::size_t off_floor_steps = 0;  ///< steps whose estimate lay outside the walkable area
};

/// The particle filter over a walk's steps. `mask` optional (no walls without it).
[[nodiscard]] IndoorTrack localise(const PreparedWalk& walk, const MagneticMap& map, const FloorMask* mask,
                                   const IndoorStart& start, const LocaliseSettings& settings = {});

/// Errors at the waypoints after the start (the first waypoint, the start itself, is left out).
struct WaypointErrors {
  std::vector<double> error_m;  ///< per waypoint after the first
  double mean_m = 0, max_m = 0;
};
[[nodiscard]] WaypointErrors waypoint_errors(const PreparedWalk& walk, const std::vector<Eigen::Vector2d>& track,
                                             const IndoorStart& start);

/// The 4D trajectory of an indoor walk at every IMU sample: x, y on the floor (metres, the floor
/// frame as ENU: x east-like, y north-like, z = 0), the AHRS attitude turned into the floor frame,
/// the velocity from the track, zeta = c (t - t0) and the Lorentz quantities as for every run.
[[nodiscard]] std::vector<imu::Pose4D> indoor_trajectory(const PreparedWalk& walk,
                                                         const std::vector<Eigen::Vector2d>& track,
                                                         const IndoorStart& start, double heading_offset_rad,
                                                         const imu::PositionerSettings& settings);

}  // namespace nav4d::indoor

namespace nav4d::indoor {

/// One indoor walk as `nav4d run WALK --floor DIR [--magmap MAP]` positions it.
struct IndoorRunOptions {
  std::optional<std::filesystem::path> floor_dir;  ///< floor_info.json and floor_image.png (walls)
  std::optional<std::filesystem::path> magmap;     ///< a map of `nav4d magmap build`; none: PDR alone
  LocaliseSettings localise;
  StepSettings steps;
};

struct IndoorRun {
  std::vector<imu::Pose4D> poses;       ///< at every IMU sample, floor metres (see indoor_trajectory)
  imu::PositionerStats attitude_stats;  ///< of the AHRS behind the headings
  std::string method;                   ///< "magnetic map" or "pdr"
  IndoorStart start;
  double weinberg_k = kDefaultWeinbergK, heading_offset_rad = 0;
  std::string calibration;  ///< where k and the heading offset came from
  std::size_t steps = 0, steps_with_data = 0, off_floor_steps = 0, resamples = 0;
  std::optional<WaypointErrors> errors, pdr_errors;  ///< with waypoints after the first
  std::vector<std::string> notes;                    ///< fallbacks and choices, one sentence each
  std::map<std::string, std::size_t> skipped_records;
  std::size_t waypoints = 0;
  std::optional<MagneticMap> map;            ///< the map localised on (with options.magmap)
  std::optional<io::FloorInfo> floor;        ///< the floor (with options.floor_dir)
  std::vector<Eigen::Vector2d> waypoint_xy;  ///< the walk's waypoints, floor metres
};

/// Reads nothing but the given trace and files: prepares the walk, loads the map (checking it is of
/// the walk's floor and size), localises with it or dead-reckons without it, scores both at the
/// waypoints. Throws InvalidArgument for a map of another floor, IoError/ParseError for bad files.
[[nodiscard]] IndoorRun run_indoor(io::IndoorTrace trace, const imu::PositionerSettings& settings,
                                   const IndoorRunOptions& options);

/// A run on a map: the map's picture (the field magnitude over the floor image, as `nav4d magmap
/// build` draws it) with the run's track (red, its start a green dot) and the walk's waypoints
/// (black rings) over it, as PNG; `poses` are the run's (IndoorRun::poses, or where the caller
/// moved them). Throws InvalidArgument for a run without a map.
void write_run_map_picture(const IndoorRun& run, const std::vector<imu::Pose4D>& poses,
                           const std::filesystem::path& file);

/// `nav4d magmap build`: the map of the walks (trace files, or folders of them) on a floor,
/// written to `out` (JSON) with a picture beside it (`out` with .png: the field magnitude over the
/// floor image). Returns the map.
struct MagmapBuildResult {
  MagneticMap map;
  std::filesystem::path file, picture;
  std::size_t walks_read = 0, walks_without_waypoints = 0;
  double build_ms = 0;
};
[[nodiscard]] MagmapBuildResult build_magmap(const std::vector<std::filesystem::path>& walks,
                                             const std::filesystem::path& floor_dir, const std::filesystem::path& out,
                                             const imu::PositionerSettings& settings = {}, const MapSettings& map = {});

}  // namespace nav4d::indoor
