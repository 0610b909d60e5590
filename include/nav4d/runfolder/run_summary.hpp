/// @file
/// @brief The typed summary of a run: what `nav4d run` returns, writes as summary.json and
/// `nav4d report` reads back, with one to/from-JSON pair per section (docs/formats.md).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "nav4d/eval/trajectory_metrics.hpp"
#include "nav4d/imu/imu_types.hpp"

namespace nav4d::runfolder {

/// summary.json's "recording".
struct RecordingInfo {
  std::string source;
  std::string format;  ///< imu::to_string(RecordingFormat)
  double imu_rate_hz = 0.0;
  std::size_t imu_samples = 0, mag_samples = 0, truth_samples = 0;
};

/// summary.json's "rejected", "updates" and "alignment": what the positioner's updates did.
struct EstimatorCounts {
  std::size_t zupt_rejected = 0, zupt_forced = 0, accel_rejected = 0, mag_rejected = 0, superluminal_clamped = 0;
  std::size_t zupt_updates = 0, gravity_updates = 0, mag_used = 0;
  std::size_t gap_resets = 0;  ///< IMU gaps not integrated across (velocity reset)
  double longest_gap_reset_s = 0.0;
  double align_accel_std_mps2 = 0.0, align_gyro_std_radps = 0.0;
  bool align_stationary = true;
  std::string noise_source;
  bool magnetometer = false;  ///< used (present and enabled)
};

/// summary.json's "settings": the positioner's settings as spelled on the command line.
struct RunSettings {
  double c_mps = 1.0;
  std::string tau_reading, superluminal, world_frame, mode;
  double align_s = 1.0;
  bool use_mag = true;
  int cov_block = 8;
  bool smooth = false;
  double stationary_window_s = 0.2;
  std::size_t stationary_hold_in = 10;
  double stationary_threshold = 2.5;
  double zupt_sigma_mps = 0.0, mag_heading_sigma_rad = 0.0;
};

/// summary.json's "vio" (visual fixed points).
struct VioInfo {
  std::size_t frames = 0, frames_used = 0, frames_unreadable = 0, frames_unmatched = 0, frames_missing = 0;
  double median_tracks_per_frame = 0.0, median_stereo_matches_per_frame = 0.0;
  std::size_t tracks_lost = 0, rejected_ransac = 0, rejected_gate = 0, landmarks = 0, anchors = 0;
  std::string initialisation;
  double initialised_t_s = 0.0, camera_time_offset_s = 0.0, ms_per_frame_median = 0.0;
  bool camera_time_offset_estimated = false;  ///< online (--estimate-camera-offset); else as given
  double camera_time_offset_sigma_s = 0.0;    ///< the estimate's sigma at the end (0 when given)
  double ms_pyramid = 0.0, ms_temporal = 0.0, ms_detect = 0.0, ms_stereo = 0.0, ms_update = 0.0;
  std::pair<double, double> span_s{0.0, 0.0};  ///< first and last frame, s after the first IMU sample
};

/// summary.json's "gnss" (GPS as the world reference, docs/gnss.md).
struct GnssInfo {
  std::size_t fixes = 0, used = 0, rejected_gate = 0, in_outage = 0, outside_span = 0, skipped_by_reader = 0;
  std::size_t gaps = 0, velocity_updates = 0, speed_updates = 0;
  double longest_gap_s = 0.0, speed_scale = 1.0;
  std::vector<double> travel_axis_body{1.0, 0.0, 0.0};
  double latency_s = 0.0;
  std::string latency_source, latency_note;
  std::vector<double> datum_lat_lon_h{0.0, 0.0, 0.0};  ///< deg, deg, m (ellipsoidal)
  std::vector<double> lever_arm_m{0.0, 0.0, 0.0};
  double gravity_mps2 = 0.0;
  std::string initialisation, heights = "ellipsoidal (WGS84)";
  double start_t_s = 0.0;
  /// Against the recording's geo-referenced reference (no alignment), when it has one.
  std::optional<double> horizontal_median_m, horizontal_p95_m, horizontal_max_m, vertical_median_m;
  std::optional<double> along_track_median_m, cross_track_median_m;
  std::optional<double> roll_median_deg, pitch_median_deg, yaw_median_deg;
  /// Per outage: start, duration, horizontal error at its end and its maximum inside it (m).
  std::vector<std::vector<double>> outages;

  /// Calls f(key, field) for every field: one list for writing and reading summary.json.
  template <class Self, class F>
  static void visit(Self& g, F&& f) {
    f("fixes", g.fixes), f("used", g.used), f("rejected_gate", g.rejected_gate), f("in_outage", g.in_outage);
    f("outside_span", g.outside_span), f("skipped_by_reader", g.skipped_by_reader), f("gaps", g.gaps);
    f("velocity_updates", g.velocity_updates), f("speed_updates", g.speed_updates);
    f("longest_gap_s", g.longest_gap_s), f("speed_scale", g.speed_scale), f("travel_axis_body", g.travel_axis_body);
    f("latency_s", g.latency_s), f("latency_source", g.latency_source), f("latency_note", g.latency_note);
    f("datum_lat_lon_h", g.datum_lat_lon_h), f("lever_arm_m", g.lever_arm_m), f("gravity_mps2", g.gravity_mps2);
    f("initialisation", g.initialisation), f("heights", g.heights), f("start_t_s", g.start_t_s);
    f("horizontal_median_m", g.horizontal_median_m), f("horizontal_p95_m", g.horizontal_p95_m);
    f("horizontal_max_m", g.horizontal_max_m), f("vertical_median_m", g.vertical_median_m);
    f("along_track_median_m", g.along_track_median_m), f("cross_track_median_m", g.cross_track_median_m);
    f("roll_median_deg", g.roll_median_deg), f("pitch_median_deg", g.pitch_median_deg);
    f("yaw_median_deg", g.yaw_median_deg), f("outages", g.outages);
  }
};

/// summary.json's "indoor" (a phone walk on a floor: PDR, the magnetic map, docs/indoor.md).
struct IndoorInfo {
  std::string method, start, calibration, floor_dir, magmap;
  std::vector<double> start_xy_m{0.0, 0.0};
  double weinberg_k = 0.0, heading_offset_deg = 0.0;
  std::size_t steps = 0, steps_with_map_data = 0, off_floor_steps = 0, resamples = 0, particles = 0, waypoints = 0;
  double share_with_map_data = 0.0;
  /// At every waypoint after the first (the start), m; PDR alone beside the map's.
  std::vector<double> waypoint_errors_m, pdr_waypoint_errors_m;
  std::optional<double> mean_error_m, max_error_m, pdr_mean_error_m, pdr_max_error_m;
  std::vector<std::string> notes;
  std::size_t skipped_records = 0;  ///< records of types the reader does not use (Wi-Fi, beacons, ...)

  template <class Self, class F>
  static void visit(Self& g, F&& f) {
    f("method", g.method), f("start", g.start), f("start_xy_m", g.start_xy_m), f("calibration", g.calibration);
    f("floor_dir", g.floor_dir), f("magmap", g.magmap), f("weinberg_k", g.weinberg_k);
    f("heading_offset_deg", g.heading_offset_deg), f("steps", g.steps), f("steps_with_map_data", g.steps_with_map_data);
    f("share_with_map_data", g.share_with_map_data), f("off_floor_steps", g.off_floor_steps);
    f("resamples", g.resamples), f("particles", g.particles), f("waypoints", g.waypoints);
    f("waypoint_errors_m", g.waypoint_errors_m), f("pdr_waypoint_errors_m", g.pdr_waypoint_errors_m);
    f("mean_error_m", g.mean_error_m), f("max_error_m", g.max_error_m), f("pdr_mean_error_m", g.pdr_mean_error_m);
    f("pdr_max_error_m", g.pdr_max_error_m), f("notes", g.notes), f("skipped_records", g.skipped_records);
  }
};

/// summary.json's "accuracy": the run against its reference (eval::RunAccuracy, flattened).
struct AccuracyInfo {
  std::optional<eval::TrajectoryErrors> se3;  ///< its transform is not written (only the scale)
  std::optional<eval::ErrorStats> ate_posyaw_m;
  std::optional<double> ate_posyaw_percent_of_distance;
  std::vector<std::pair<double, eval::ErrorStats>> rpe_percent_by_distance;  ///< segment length m
  std::optional<double> end_drift_percent_of_distance;
  std::optional<std::string> error;
  std::optional<eval::OrientationErrors> orientation;  ///< rmse and count of each part are written
  std::optional<std::string> orientation_error;
  /// A run too long to score every pose: the time grid its poses were scored on, s
  /// (eval::RunScorer); absent: every pose was scored.
  std::optional<double> scored_every_s;
};
[[nodiscard]] AccuracyInfo accuracy_info(const eval::RunAccuracy& accuracy);

struct RunTiming {
  double read_ms = 0.0, estimate_ms = 0.0, write_ms = 0.0, total_ms = 0.0;
};

/// Everything summary.json holds about a run.
struct RunSummary {
  std::string nav4d_version;
  RecordingInfo recording;
  std::vector<std::string> warnings;  ///< what the readers found suspicious (Recording::warnings)
  double duration_s = 0.0;
  std::size_t samples = 0;
  double distance_m = 0.0, top_speed_mps = 0.0, top_speed_t_s = 0.0, gamma_min = 1.0, gamma_max = 1.0;
  double share_at_rest = 0.0;
  imu::RepairCounts repairs;
  EstimatorCounts estimator;
  RunSettings settings;
  bool smoothed = false;
  std::optional<VioInfo> vio;
  std::optional<GnssInfo> gnss;
  std::optional<IndoorInfo> indoor;
  std::optional<AccuracyInfo> accuracy;
  /// The depth and perception sections, as their jobs write them (stereo_job, perception_job).
  std::optional<nlohmann::json> stereo, perception;
  RunTiming timing;
};

/// summary.json's JSON (the keys of docs/formats.md).
[[nodiscard]] nlohmann::json to_json(const RunSummary& s);
/// Reads a summary.json back; absent sections and fields keep their defaults (an older or
/// hand-made file), a field of the wrong type is a ParseError naming `file` and the field.
[[nodiscard]] RunSummary run_summary_from_json(const nlohmann::json& j, const std::string& file);

/// The JSON of trajectory errors (`nav4d eval --json`, summary.json's accuracy).
[[nodiscard]] nlohmann::json to_json(const eval::TrajectoryErrors& e);
[[nodiscard]] nlohmann::json to_json(const eval::ErrorStats& s);

}  // namespace nav4d::runfolder
