/// @file
/// @brief What each nav4d subcommand does, as one library call each, so that every front end
/// (CLI, Python, ROS) runs the same code.
#pragma once

#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "nav4d/core/json_file.hpp"

#include "nav4d/eval/trajectory_metrics.hpp"
#include "nav4d/gnss/gnss_inertial.hpp"
#include "nav4d/imu/positioner4d.hpp"
#include "nav4d/indoor/localiser.hpp"
#include "nav4d/io/recording_io.hpp"
#include "nav4d/io/trajectory_io.hpp"
#include "nav4d/runfolder/run_summary.hpp"
#include "nav4d/sim/motion_simulator.hpp"
#include "nav4d/sim/walk_simulator.hpp"
#include "nav4d/vio/vio.hpp"

namespace nav4d::jobs {

struct RunOptions {
  /// Recording (ASL folder, CSV log, BROAD .hdf5); empty: simulate the built-in default walk.
  std::optional<std::filesystem::path> recording;
  std::filesystem::path out_dir = "nav4d-out";
  imu::PositionerSettings settings;
  io::ReadOptions read;
  sim::WalkSettings default_walk;  ///< the built-in input when no recording is given
  /// The built-in input's motion: the walk with stops (default), or a hand-held or drone motion
  /// that never stops, with its rendered stereo camera (20 Hz) as visual fixed points.
  std::optional<sim::MotionSettings> default_motion;
  bool smooth = false;
  bool default_stereo = true;       ///< built-in input only: also render and match a stereo pair
  bool report = true;               ///< draw pictures/ and report.html at the end
  bool perception = true;           ///< ASL recordings with cam0/cam1: perception over time
  double camera_time_offset_s = 0;  ///< t_imu = t_camera + offset
  /// ASL recordings with cam0/ and cam1/: the cameras as visual fixed points (docs/vio.md). The
  /// run then covers the frames' span; false: IMU only over the whole recording.
  bool vision = true;
  vio::VioSettings vio;
  /// GNSS fixes to add to the recording (CSV or NMEA, io::read_gnss), on the recording's clock.
  std::optional<std::filesystem::path> gnss_file;
  double nmea_utc_to_clock_s = 0.0;  ///< NMEA fixes: recording clock = UTC time of day + this
  /// Recordings with GNSS fixes (their own or gnss_file): GPS as the world reference (docs/gnss.md);
  /// false: IMU only.
  bool use_gnss = true;
  gnss::GnssSettings gnss;
  /// A geoid grid (GTX, e.g. /usr/share/proj/egm96_15.gtx of Debian's proj-data): track.kml and
  /// track.gpx then give heights above it; without it, ellipsoidal heights (stated in the files).
  std::optional<std::filesystem::path> geoid;
  /// Ground truth from a file (TUM, EuRoC csv, ORB-SLAM3 camera file) instead of the recording's.
  std::optional<std::filesystem::path> groundtruth;
  /// The ground-truth file's poses are of the body (IMU) or of cam0 (converted with cam0's T_BS).
  io::GroundTruthFrame groundtruth_frame = io::GroundTruthFrame::kBody;
  /// Indoor phone walks (docs/indoor.md): the floor (walls, size) and the magnetic map to localise
  /// on; a walk without a map is PDR alone.
  std::optional<std::filesystem::path> floor_dir;
  std::optional<std::filesystem::path> magmap;
  indoor::LocaliseSettings localise;
  std::function<void(double)> progress;  ///< fraction done, optional
  /// Return every pose in RunResult::poses. Off, a run on the IMU alone keeps memory bounded
  /// however long the recording (the files are written as the poses come); the CLI turns it off.
  bool keep_poses = true;
};

struct RunResult {
  std::filesystem::path trajectory_tum;
  std::filesystem::path trajectory4d_csv;
  std::filesystem::path summary_json;
  std::optional<std::filesystem::path> groundtruth_tum;
  std::optional<std::filesystem::path> landmarks_ply;  ///< with vision: the visual fixed points
  std::optional<std::filesystem::path> geodetic_csv;   ///< with GNSS: trajectory_geodetic.csv (and track.*)
  std::optional<std::filesystem::path> report_html;    ///< pictures and report (unless options.report is off)
  runfolder::RunSummary summary;                       ///< what summary.json holds
  std::vector<imu::Pose4D> poses;                      ///< the 4D trajectory trajectory4d.csv holds (keep_poses)
};

/// `nav4d run`: reads (or simulates) a recording, runs the 4D positioning, writes
/// trajectory.tum, trajectory4d.csv and summary.json into out_dir (atomically).
[[nodiscard]] RunResult run(const RunOptions& options);

struct SimulateOptions {
  std::filesystem::path out_dir;
  sim::WalkSettings walk;
  /// A motion that never stops instead of the walk, written with its stereo camera (mav0/cam0,
  /// mav0/cam1: the rendered pairs, pinhole calibration and T_BS).
  std::optional<sim::MotionSettings> motion;
  bool force = false;  ///< write into a folder that is not empty (its recording files are replaced)
};
/// `nav4d simulate`: writes a simulated walk (or motion with cameras) in the ASL layout; returns
/// the recording's folder.
/// Throws InvalidArgument, before writing anything, if out_dir exists and is not empty (a real
/// recording there would be overwritten in part) unless `force`.
std::filesystem::path simulate(const SimulateOptions& options);

struct EvalOptions {
  std::filesystem::path ground_truth;
  std::filesystem::path estimate;
  eval::Alignment alignment = eval::Alignment::kSe3;
  double rpe_delta_s = 1.0;
  double max_dt_s = 0.01;
  std::optional<std::filesystem::path> json_out;
};
/// `nav4d eval`: ATE and RPE of a trajectory against ground truth (TUM or EuRoC files).
[[nodiscard]] eval::TrajectoryErrors evaluate(const EvalOptions& options);

}  // namespace nav4d::jobs
