/// @file
/// @brief The sections of summary.json made from what the library returns.
#include "nav4d/runfolder/summary_of.hpp"

#include <cmath>

#include "nav4d/core/format.hpp"
#include "nav4d/core/version.hpp"
#include "nav4d/geo/track_files.hpp"
#include "nav4d/gnss/gnss_score.hpp"
#include "nav4d/runfolder/layout.hpp"

namespace nav4d::runfolder {

namespace {

RunSettings run_settings(const imu::PositionerSettings& s, bool smooth) {
  RunSettings r;
  r.c_mps = s.c;
  r.tau_reading = name_of(spacetime::kTauReadingNames, s.tau);
  r.superluminal = name_of(imu::kSuperluminalPolicyNames, s.superluminal);
  r.world_frame = name_of(kWorldFrameNames, s.frame);
  r.mode = name_of(imu::kEstimatorModeNames, s.mode);
  r.align_s = s.align_s;
  r.use_mag = s.use_mag;
  r.cov_block = s.cov_block;
  r.smooth = smooth;
  r.stationary_window_s = s.stationary.window_s;
  r.stationary_hold_in = s.stationary.hold_in;
  r.stationary_threshold = s.stationary.threshold;
  r.zupt_sigma_mps = s.ins.zupt_sigma_mps;
  r.mag_heading_sigma_rad = s.ins.mag_heading_sigma_rad;
  return r;
}

}  // namespace

VioInfo vio_info(const vio::VioStats& vs, std::int64_t t0_ns) {
  VioInfo v;
  v.frames = vs.frames;
  v.frames_used = vs.frames_used;
  v.frames_unreadable = vs.frames_unreadable;
  v.frames_unmatched = vs.frames_unmatched;
  v.frames_missing = vs.frames_missing;
  v.median_tracks_per_frame = vs.median_tracks;
  v.median_stereo_matches_per_frame = vs.median_stereo;
  v.tracks_lost = vs.lost;
  v.rejected_ransac = vs.rejected_ransac;
  v.rejected_gate = vs.gated;
  v.landmarks = vs.landmarks;
  v.anchors = vs.anchors;
  v.initialisation = vs.initialisation;
  v.initialised_t_s = vs.initialised_t_s;
  v.camera_time_offset_s = vs.time_offset_s;
  v.camera_time_offset_estimated = vs.time_offset_estimated;
  v.camera_time_offset_sigma_s = vs.time_offset_sigma_s;
  v.ms_per_frame_median = vs.ms_per_frame_median;
  v.ms_pyramid = vs.ms_pyramid;
  v.ms_temporal = vs.ms_temporal;
  v.ms_detect = vs.ms_detect;
  v.ms_stereo = vs.ms_stereo;
  v.ms_update = vs.ms_update;
  const double t0 = static_cast<double>(t0_ns) * 1e-9;
  v.span_s = {static_cast<double>(vs.first_frame_t_ns) * 1e-9 - t0,
              static_cast<double>(vs.last_frame_t_ns) * 1e-9 - t0};
  return v;
}

GnssInfo gnss_info(const gnss::GnssResult& g, const imu::Recording& rec, const imu::Trajectory4D& traj,
                   WorldFrame frame, const std::vector<gnss::Outage>& outages) {
  const gnss::GnssStats& st = g.stats;
  GnssInfo i;
  i.fixes = st.fixes;
  i.used = st.used;
  i.rejected_gate = st.rejected_gate;
  i.in_outage = st.in_outage;
  i.outside_span = st.outside_span;
  i.skipped_by_reader = rec.repairs.gnss_fixes_skipped;
  i.gaps = st.gaps;
  i.velocity_updates = st.velocity_updates;
  i.speed_updates = st.speed_updates;
  i.longest_gap_s = st.longest_gap_s;
  i.speed_scale = st.speed_scale;
  i.travel_axis_body = {st.travel_axis_body.x(), st.travel_axis_body.y(), st.travel_axis_body.z()};
  i.latency_s = st.latency_s;
  i.latency_source = std::string(name_of(gnss::kLatencySourceNames, st.latency_source));
  i.latency_note = st.latency_note;
  i.datum_lat_lon_h = {st.datum.lat_deg, st.datum.lon_deg, st.datum.h_m};
  i.lever_arm_m = {st.lever_arm_m.x(), st.lever_arm_m.y(), st.lever_arm_m.z()};
  i.gravity_mps2 = st.gravity_mps2;
  i.initialisation = st.initialisation;
  i.start_t_s = st.start_t_s;
  const auto score = gnss::score_against_truth(rec, traj.poses, frame, st.datum, outages);
  if (!score) return i;
  const eval::LocalFrameErrors& e = score->errors;
  i.horizontal_median_m = e.horizontal_m.median;
  i.horizontal_p95_m = e.horizontal_p95_m;
  i.horizontal_max_m = e.horizontal_m.max;
  i.vertical_median_m = e.vertical_m.median;
  i.along_track_median_m = e.along_track_m.median;
  i.cross_track_median_m = e.cross_track_m.median;
  i.roll_median_deg = e.roll_deg.median;
  i.pitch_median_deg = e.pitch_deg.median;
  i.yaw_median_deg = e.yaw_deg.median;
  for (const auto& o : score->outages) {
    i.outages.push_back({o.outage.start_s, o.outage.duration_s, o.at_end_m, o.max_m});
  }
  return i;
}

std::filesystem::path write_gnss_files(const std::filesystem::path& dir, const std::vector<imu::Pose4D>& poses,
                                       WorldFrame frame, const gnss::GnssResult& g, const std::string& name,
                                       std::shared_ptr<const geo::GeoidGrid> geoid) {
  const auto track = gnss::geodetic_track(poses, frame, g.stats.datum, g.sigma);
  geo::TrackFileOptions to;
  to.name = name;
  to.geoid = std::move(geoid);
  const std::filesystem::path csv = dir / run_files::kGeodetic;
  geo::write_geodetic_csv(csv, track);
  geo::write_geojson(dir / run_files::kTrackGeojson, track, to);
  geo::write_kml(dir / run_files::kTrackKml, track, to);
  geo::write_gpx(dir / run_files::kTrackGpx, track, to);
  gnss::write_fixes_csv(dir / run_files::kGnssFixes, g.fixes, frame);
  return csv;
}

IndoorInfo indoor_info(const indoor::IndoorRun& r, const IndoorSources& sources) {
  IndoorInfo i;
  i.method = r.method;
  i.start = r.start.source;
  i.start_xy_m = {r.start.p.x(), r.start.p.y()};
  i.calibration = r.calibration;
  if (sources.floor_dir) i.floor_dir = sources.floor_dir->string();
  if (sources.magmap) i.magmap = sources.magmap->string();
  i.weinberg_k = r.weinberg_k;
  i.heading_offset_deg = r.heading_offset_rad * 180.0 / M_PI;
  i.steps = r.steps;
  i.steps_with_map_data = r.steps_with_data;
  i.share_with_map_data = r.steps > 0 ? static_cast<double>(r.steps_with_data) / static_cast<double>(r.steps) : 0.0;
  i.off_floor_steps = r.off_floor_steps;
  i.resamples = r.resamples;
  if (sources.magmap) i.particles = static_cast<std::size_t>(sources.particles);
  i.waypoints = r.waypoints;
  if (r.errors) {
    i.waypoint_errors_m = r.errors->error_m;
    i.mean_error_m = r.errors->mean_m;
    i.max_error_m = r.errors->max_m;
  }
  if (r.pdr_errors) {
    i.pdr_waypoint_errors_m = r.pdr_errors->error_m;
    i.pdr_mean_error_m = r.pdr_errors->mean_m;
    i.pdr_max_error_m = r.pdr_errors->max_m;
  }
  i.notes = r.notes;
  for (const auto& [type, n] : r.skipped_records) i.skipped_records += n;
  return i;
}

RunSummary summary_of(const imu::Recording& info, const SampleCounts& counts, const imu::TrajectoryFigures& fig,
                      std::size_t poses, const imu::PositionerStats& st, bool smoothed,
                      const imu::PositionerSettings& settings, bool smooth) {
  const imu::Recording& rec = info;
  RunSummary s;
  s.nav4d_version = version();
  s.recording = {rec.source,  std::string(imu::to_string(rec.format)), st.imu_rate_hz, counts.imu, counts.mag,
                 counts.truth};
  s.warnings = rec.warnings;
  s.duration_s = fig.duration_s;
  s.samples = poses;
  s.distance_m = fig.distance_m;
  s.top_speed_mps = fig.top_speed_mps;
  s.top_speed_t_s = fig.top_speed_t_s;
  s.gamma_min = fig.gamma_min;
  s.gamma_max = fig.gamma_max;
  s.share_at_rest = poses == 0 ? 0.0 : static_cast<double>(st.rest_samples) / static_cast<double>(poses);
  s.repairs = rec.repairs;
  EstimatorCounts& e = s.estimator;
  e.zupt_rejected = st.zupt_rejected;
  e.zupt_forced = st.zupt_forced;
  s.warnings.insert(s.warnings.end(), st.warnings.begin(), st.warnings.end());
  e.gap_resets = st.gaps_reset;
  e.longest_gap_reset_s = st.longest_gap_reset_s;
  if (st.gaps_reset > 0) {
    s.warnings.push_back("IMU: " + std::to_string(st.gaps_reset) + " gap(s) longer than " +
                         fmt_num(settings.max_gap_s) + " s (the longest " + fmt_num(st.longest_gap_reset_s) +
                         " s) were not integrated across: the attitude was kept, the velocity reset to unknown; the "
                         "position after each is uncertain by the gap times " +
                         fmt_num(settings.gap_speed_sigma_mps) + " m/s");
  }
  e.accel_rejected = st.accel_rejected;
  e.mag_rejected = st.mag_rejected;
  e.superluminal_clamped = st.superluminal_clamped;
  e.zupt_updates = st.zupt_updates;
  e.gravity_updates = st.gravity_updates;
  e.mag_used = st.mag_used;
  e.align_accel_std_mps2 = st.align_accel_std;
  e.align_gyro_std_radps = st.align_gyro_std;
  e.align_stationary = st.align_stationary;
  e.noise_source = st.noise_source;
  e.magnetometer = st.mag_available && settings.use_mag;
  s.settings = run_settings(settings, smooth);
  s.smoothed = smoothed;
  return s;
}

}  // namespace nav4d::runfolder
