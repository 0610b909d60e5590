/// @file
/// @brief The subcommands' library calls.
#include "nav4d/jobs/jobs.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <future>
#include <iomanip>
#include <sstream>

#include "nav4d/core/atomic_file.hpp"
#include "nav4d/core/error.hpp"
#include "nav4d/core/format.hpp"
#include "nav4d/core/memory.hpp"
#include "nav4d/core/version.hpp"
#include "nav4d/geo/geodesy.hpp"
#include "nav4d/geo/track_files.hpp"
#include "nav4d/gnss/gnss_score.hpp"
#include "nav4d/io/camera_io.hpp"
#include "nav4d/io/gnss_io.hpp"
#include "nav4d/io/indoor_io.hpp"
#include "nav4d/io/trajectory_io.hpp"
#include "nav4d/jobs/perception_job.hpp"
#include "nav4d/jobs/report_job.hpp"
#include "nav4d/jobs/run_folder.hpp"
#include "nav4d/jobs/stereo_job.hpp"
#include "nav4d/viz/canvas.hpp"

namespace nav4d::jobs {
namespace fs = std::filesystem;
using nlohmann::json;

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

VioInfo vio_info(const vio::VioStats& vs, std::int64_t t0_ns) {
  VioInfo v;
  v.frames = vs.frames;
  v.frames_used = vs.frames_used;
  v.frames_unreadable = vs.frames_unreadable;
  v.frames_unmatched = vs.frames_unmatched;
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

/// summary.json's "gnss": what the fusion did, and its errors against a geo-referenced truth.
GnssInfo gnss_info(const gnss::GnssResult& g, const imu::Recording& rec, const imu::Trajectory4D& traj,
                   const RunOptions& options) {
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
  const auto score = gnss::score_against_truth(rec, traj.poses, options.settings.frame, st.datum, options.gnss.outages);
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

/// The summary of a positioned recording (without accuracy, depth, perception and timing).
IndoorInfo indoor_info(const indoor::IndoorRun& r, const RunOptions& options) {
  IndoorInfo i;
  i.method = r.method;
  i.start = r.start.source;
  i.start_xy_m = {r.start.p.x(), r.start.p.y()};
  i.calibration = r.calibration;
  if (options.floor_dir) i.floor_dir = options.floor_dir->string();
  if (options.magmap) i.magmap = options.magmap->string();
  i.weinberg_k = r.weinberg_k;
  i.heading_offset_deg = r.heading_offset_rad * 180.0 / M_PI;
  i.steps = r.steps;
  i.steps_with_map_data = r.steps_with_data;
  i.share_with_map_data = r.steps > 0 ? static_cast<double>(r.steps_with_data) / static_cast<double>(r.steps) : 0.0;
  i.off_floor_steps = r.off_floor_steps;
  i.resamples = r.resamples;
  if (options.magmap) i.particles = static_cast<std::size_t>(options.localise.particles);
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

RunSummary summarize(const imu::Recording& rec, const imu::Trajectory4D& traj, const RunOptions& options) {
  const auto& p = traj.poses;
  const auto& st = traj.stats;
  const imu::TrajectoryFigures fig = imu::figures_of(p);
  RunSummary s;
  s.nav4d_version = version();
  s.recording = {rec.source,     std::string(imu::to_string(rec.format)),
                 st.imu_rate_hz, rec.imu.size(),
                 rec.mag.size(), rec.truth.size()};
  s.warnings = rec.warnings;
  s.duration_s = fig.duration_s;
  s.samples = p.size();
  s.distance_m = fig.distance_m;
  s.top_speed_mps = fig.top_speed_mps;
  s.top_speed_t_s = fig.top_speed_t_s;
  s.gamma_min = fig.gamma_min;
  s.gamma_max = fig.gamma_max;
  s.share_at_rest = p.empty() ? 0.0 : static_cast<double>(st.rest_samples) / static_cast<double>(p.size());
  s.repairs = rec.repairs;
  EstimatorCounts& e = s.estimator;
  e.zupt_rejected = st.zupt_rejected;
  e.zupt_forced = st.zupt_forced;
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
  e.magnetometer = st.mag_available && options.settings.use_mag;
  s.settings = run_settings(options.settings, options.smooth);
  s.smoothed = traj.smoothed;
  return s;
}

}  // namespace

RunResult run(const RunOptions& options) {
  const auto t_start = std::chrono::steady_clock::now();
  options.settings.validate();
  if (options.report) (void)viz::pdf_creation_date();  // a malformed SOURCE_DATE_EPOCH stops here
  options.gnss.validate();
  imu::Recording rec;
  std::optional<io::IndoorTrace> trace;  // an indoor phone walk (docs/indoor.md)
  if (options.recording) {
    io::ReadOptions read = options.read;
    if (options.gnss.origin) read.datum = options.gnss.origin;
    if (!fs::is_directory(*options.recording) && io::is_indoor_trace(*options.recording)) {
      trace = io::read_indoor_trace(*options.recording);
      rec = trace->rec;
    } else {
      rec = io::read_recording(*options.recording, read);
    }
  } else {
    rec = options.default_motion ? sim::simulate_motion(*options.default_motion)
                                 : sim::simulate_walk(options.default_walk);
  }
  // The stereo rig of an ASL folder, if it has one.
  std::optional<fs::path> stereo_root;
  if (options.recording && rec.format == imu::RecordingFormat::kAsl && fs::is_directory(*options.recording)) {
    try {
      stereo_root = io::find_stereo_root(*options.recording);
    } catch (const IoError&) {
    }
  }
  if ((options.floor_dir || options.magmap) && !trace) {
    throw InvalidArgument(
        "--floor and --magmap are for indoor phone walks (traces of the Indoor Location Competition "
        "format, docs/indoor.md); '" +
        (options.recording ? options.recording->string() : std::string("the built-in input")) + "' is not one");
  }
  if (options.groundtruth) {
    Eigen::Isometry3d t_body_gt = Eigen::Isometry3d::Identity();  // the body <- the poses' sensor
    if (options.groundtruth_frame == GroundTruthFrame::kCam0) {
      if (!stereo_root) {
        throw InvalidArgument("--groundtruth-frame cam0 needs a recording with cam0/sensor.yaml (for its T_BS)");
      }
      t_body_gt = io::read_camera_yaml(*stereo_root / "cam0" / "sensor.yaml").t_body_sensor;
    }
    rec.truth = io::read_truth(*options.groundtruth, t_body_gt);
    rec.truth_frame = std::nullopt;  // the file's own frame
  }
  if (options.gnss_file) {
    const io::GnssLog log = io::read_gnss(*options.gnss_file, options.nmea_utc_to_clock_s);
    rec.gnss = log.fixes;
    rec.repairs.gnss_fixes_skipped += log.skipped;
  }
  const auto t_read = std::chrono::steady_clock::now();
  ensure_directory(options.out_dir);
  std::optional<vio::VioResult> visual;
  if (options.vision && stereo_root) {
    vio::VioSettings vs = options.vio;
    vs.camera_time_offset_s = options.camera_time_offset_s;
    visual = vio::run_visual_inertial(rec, *stereo_root, options.settings, vs, options.smooth, options.progress);
  } else if (options.vision && !options.recording && options.default_motion) {
    visual = vio::run_visual_inertial(rec, sim::motion_stereo_sequence(rec, *options.default_motion), options.settings,
                                      options.vio, options.smooth, options.progress);
  }
  std::optional<indoor::IndoorRun> indoors;
  if (trace) {
    indoor::IndoorRunOptions io_options;
    io_options.floor_dir = options.floor_dir;
    io_options.magmap = options.magmap;
    io_options.localise = options.localise;
    indoors = indoor::run_indoor(std::move(*trace), options.settings, io_options);
  }
  std::optional<gnss::GnssResult> geo_ref;
  if (!visual && !indoors && options.use_gnss && rec.gnss.size() >= 2) {
    geo_ref = gnss::run_gnss_inertial(rec, options.settings, options.gnss, options.smooth, options.progress);
  }
  imu::Trajectory4D traj = visual    ? std::move(visual->trajectory)
                           : geo_ref ? std::move(geo_ref->trajectory)
                           : indoors ? imu::Trajectory4D{std::move(indoors->poses), indoors->attitude_stats, false}
                                     : imu::run_positioning(rec, options.settings, options.smooth, options.progress);
  const auto t_est = std::chrono::steady_clock::now();

  RunResult r;
  r.trajectory_tum = options.out_dir / run_files::kTrajectoryTum;
  r.trajectory4d_csv = options.out_dir / run_files::kTrajectory4d;
  r.summary_json = options.out_dir / run_files::kSummary;
  // The output files are written on their own threads while the summary and the scores are made.
  // Everything a writer thread reads is declared before `writes`, whose futures wait for their
  // threads when destroyed, also when an exception unwinds this function.
  const StampedTrajectory est = io::to_stamped(traj.poses);
  ReferenceTrajectory ref;  // ground truth in the output frame
  std::vector<std::future<void>> writes;
  writes.push_back(std::async(std::launch::async, [&] { io::write_tum(r.trajectory_tum, est); }));
  writes.push_back(std::async(std::launch::async, [&] { io::write_trajectory4d(r.trajectory4d_csv, traj.poses); }));

  RunSummary summary = summarize(rec, traj, options);
  if (visual) {
    r.landmarks_ply = options.out_dir / run_files::kLandmarks;
    vio::write_landmarks_ply(*r.landmarks_ply, visual->landmarks, options.settings, rec.imu.front().t_ns);
    summary.vio = vio_info(visual->stats, rec.imu.front().t_ns);
  }
  if (geo_ref) {
    // GPS as the reference: the track in WGS84/ECEF and in the map formats.
    r.geodetic_csv = options.out_dir / run_files::kGeodetic;
    const auto track = gnss::geodetic_track(traj.poses, options.settings.frame, geo_ref->stats.datum, geo_ref->sigma);
    geo::TrackFileOptions to;
    to.name = "nav4d: " + rec.source;
    geo::write_geodetic_csv(*r.geodetic_csv, track);
    geo::write_geojson(options.out_dir / run_files::kTrackGeojson, track, to);
    geo::write_kml(options.out_dir / run_files::kTrackKml, track, to);
    geo::write_gpx(options.out_dir / run_files::kTrackGpx, track, to);
    gnss::write_fixes_csv(options.out_dir / run_files::kGnssFixes, geo_ref->fixes, options.settings.frame);
    summary.gnss = gnss_info(*geo_ref, rec, traj, options);
  }
  if (indoors) summary.indoor = indoor_info(*indoors, options);
  // Ground truth present (simulated, EuRoC, BROAD): write it next to the estimate and score it.
  if (!rec.truth.empty()) {
    ref = imu::reference_trajectory(rec, options.settings.frame);
    if (ref.complete.size() >= 3) {
      r.groundtruth_tum = options.out_dir / run_files::kGroundTruthTum;
      writes.push_back(std::async(std::launch::async, [&] { io::write_tum(*r.groundtruth_tum, ref.complete); }));
    }
    summary.accuracy = accuracy_info(eval::score_run(ref, est, options.settings.mode == imu::EstimatorMode::kIns));
  }
  for (auto& w : writes) {
    if (w.valid()) w.get();
  }
  // The built-in default also shows depth: a rendered stereo pair of the simulator's scene.
  if (!options.recording && options.default_stereo && !options.default_motion) {
    summary.stereo = simulated_stereo(options.out_dir / run_files::kStereo);
    PerceptionOptions po;
    po.settings.c = options.settings.c;
    summary.perception = perceive_simulated(rec, traj.poses, options.out_dir / run_files::kPerception, po);
  } else if (options.perception && stereo_root) {
    // A recording with stereo cameras: depth, dynamic depth and sensor maps, the 4D cloud.
    PerceptionOptions po;
    po.settings.c = options.settings.c;
    po.time_offset_s = options.camera_time_offset_s;
    summary.perception = perceive_asl(*options.recording, traj.poses, options.out_dir / run_files::kPerception, po);
  }
  const auto t_end = std::chrono::steady_clock::now();
  const auto ms = [](auto a, auto b) { return std::chrono::duration<double, std::milli>(b - a).count(); };
  summary.timing = {ms(t_start, t_read), ms(t_read, t_est), ms(t_est, t_end), ms(t_start, t_end)};
  write_json(r.summary_json, to_json(summary));
  r.summary = std::move(summary);
  if (options.report) r.report_html = report(options.out_dir, traj.poses, r.summary);
  r.poses = std::move(traj.poses);
  return r;
}

fs::path simulate(const SimulateOptions& options) {
  std::error_code ec;
  if (!options.force && fs::is_directory(options.out_dir, ec) && !fs::is_empty(options.out_dir, ec)) {
    throw InvalidArgument("output folder '" + options.out_dir.string() +
                          "' is not empty: a recording there would be overwritten in part; choose an empty or new "
                          "folder, or pass --force");
  }
  if (options.motion) {
    const imu::Recording rec = sim::simulate_motion(*options.motion);
    io::write_asl(rec, options.out_dir);
    stereo::write_asl_cameras(sim::motion_stereo_sequence(rec, *options.motion), options.out_dir / "mav0");
    return options.out_dir;
  }
  const imu::Recording rec = sim::simulate_walk(options.walk);
  io::write_asl(rec, options.out_dir);
  return options.out_dir;
}

eval::TrajectoryErrors evaluate(const EvalOptions& options) {
  const StampedTrajectory gt = io::read_trajectory(options.ground_truth);
  const StampedTrajectory est = io::read_trajectory(options.estimate);
  const auto e = eval::evaluate(gt, est, options.alignment, options.rpe_delta_s, options.max_dt_s);
  if (options.json_out) write_json(*options.json_out, to_json(e));
  return e;
}

std::string to_table(const eval::TrajectoryErrors& e) {
  std::ostringstream os;
  os << std::fixed << std::setprecision(4);
  os << "alignment " << eval::to_string(e.alignment) << ", " << e.matched << " matched poses, "
     << "ground-truth length " << e.gt_length_m << " m";
  if (e.alignment == eval::Alignment::kSim3) os << ", scale " << e.transform.s;
  os << "\n";
  os << std::left << std::setw(22) << "metric" << std::right << std::setw(10) << "rmse" << std::setw(10) << "mean"
     << std::setw(10) << "median" << std::setw(10) << "max"
     << "\n";
  const auto row = [&](const char* name, const eval::ErrorStats& s) {
    os << std::left << std::setw(22) << name << std::right << std::setw(10) << s.rmse << std::setw(10) << s.mean
       << std::setw(10) << s.median << std::setw(10) << s.max << "\n";
  };
  row("ATE trans [m]", e.ate_m);
  row("ATE rot [deg]", e.ate_rot_deg);
  std::ostringstream rp;
  rp << "RPE trans/" << e.rpe_delta_s << "s [m]";
  row(rp.str().c_str(), e.rpe_trans_m);
  row("RPE rot [deg]", e.rpe_rot_deg);
  os << "ATE rmse / distance: " << std::setprecision(3) << e.ate_percent_of_distance() << " %\n";
  return os.str();
}

}  // namespace nav4d::jobs
