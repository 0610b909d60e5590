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
#include "nav4d/io/camera_io.hpp"
#include "nav4d/io/trajectory_io.hpp"
#include "nav4d/jobs/perception_job.hpp"
#include "nav4d/jobs/report_job.hpp"
#include "nav4d/jobs/stereo_job.hpp"
#include "nav4d/viz/canvas.hpp"

namespace nav4d::jobs {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

json stats_json(const eval::ErrorStats& s) {
  return {{"rmse", s.rmse}, {"mean", s.mean}, {"median", s.median}, {"std", s.std},
          {"min", s.min},   {"max", s.max},   {"count", s.count}};
}

std::string tau_name(spacetime::TauReading t) { return t == spacetime::TauReading::kGamma ? "gamma" : "gamma-1"; }

json settings_json(const imu::PositionerSettings& s, bool smooth) {
  return {
      {"c_mps", s.c},
      {"tau_reading", tau_name(s.tau)},
      {"superluminal", s.superluminal == imu::SuperluminalPolicy::kError ? "error" : "clamp"},
      {"world_frame", to_string(s.frame)},
      {"mode", s.mode == imu::EstimatorMode::kIns ? "ins" : "ahrs"},
      {"align_s", s.align_s},
      {"use_mag", s.use_mag},
      {"cov_block", s.cov_block},
      {"smooth", smooth},
      {"stationary",
       {{"window_s", s.stationary.window_s}, {"hold_in", s.stationary.hold_in}, {"threshold", s.stationary.threshold}}},
      {"zupt_sigma_mps", s.ins.zupt_sigma_mps},
      {"mag_heading_sigma_rad", s.ins.mag_heading_sigma_rad}};
}

}  // namespace

vio::StereoSequence simulated_sequence(const imu::Recording& rec, const sim::MotionSettings& motion) {
  // Frames at the camera rate on the IMU's grid, rendered from the exact pose of the body.
  const sim::StereoRigModel rig = sim::motion_rig();
  const Eigen::Isometry3d t_bc = sim::motion_body_camera();
  const auto every = static_cast<std::size_t>(std::max(1L, std::lround(motion.imu_rate_hz / motion.camera_rate_hz)));
  vio::StereoSequence seq;
  seq.calib.f = rig.f;
  seq.calib.cx0 = rig.cx;
  seq.calib.cy = rig.cy;
  seq.calib.baseline_m = rig.baseline_m;
  seq.t_body_cam = t_bc;
  seq.name = rec.source;
  std::vector<std::size_t> at;
  for (std::size_t i = every; i < rec.truth.size(); i += every) {
    at.push_back(i);
    seq.stamps_ns.push_back(rec.truth[i].t_ns);
  }
  const auto scene = std::make_shared<const sim::StereoScene>(sim::motion_scene());
  const std::int64_t t0 = rec.truth.front().t_ns;
  seq.read = [&rec, scene, rig, t_bc, at, t0, seed = motion.seed](std::size_t k) {
    const imu::TruthSample& g = rec.truth[at[k]];
    Eigen::Isometry3d t_wb = Eigen::Isometry3d::Identity();
    t_wb.linear() = g.q_world_body.toRotationMatrix();
    t_wb.translation() = g.p_world;
    const double t = static_cast<double>(g.t_ns - t0) * 1e-9;
    sim::RenderedPair r = sim::render_stereo(*scene, rig, t_wb * t_bc, t, seed * 1'000'003ULL + k);
    return stereo::StereoPair{std::move(r.left), std::move(r.right), std::nullopt};
  };
  return seq;
}

std::vector<imu::TruthSample> read_groundtruth(const fs::path& file, RunOptions::GroundTruthFrame frame,
                                               const std::optional<fs::path>& stereo_root) {
  const StampedTrajectory gt = io::read_trajectory(file);
  Eigen::Isometry3d t_cam_body = Eigen::Isometry3d::Identity();
  if (frame == RunOptions::GroundTruthFrame::kCam0) {
    if (!stereo_root) {
      throw InvalidArgument("--groundtruth-frame cam0 needs a recording with cam0/sensor.yaml (for its T_BS)");
    }
    t_cam_body = io::read_camera_yaml(*stereo_root / "cam0" / "sensor.yaml").t_body_sensor.inverse();
  }
  std::vector<imu::TruthSample> out;
  out.reserve(gt.size());
  for (const auto& g : gt) {
    Eigen::Isometry3d t_w = Eigen::Isometry3d::Identity();
    t_w.linear() = g.q.normalized().toRotationMatrix();
    t_w.translation() = g.p;
    const Eigen::Isometry3d t_wb = t_w * t_cam_body;
    imu::TruthSample s;
    s.t_ns = g.t_ns;
    s.p_world = t_wb.translation();
    s.q_world_body = Eigen::Quaterniond(t_wb.linear()).normalized();
    out.push_back(s);
  }
  return out;
}

void write_landmarks_ply(const fs::path& file, const std::vector<vio::Landmark>& landmarks,
                         const imu::PositionerSettings& settings, std::int64_t t0_ns) {
  const Eigen::Matrix3d r_fe = rotation_from_enu(settings.frame);
  write_file_atomically(file, [&](std::ostream& os) {
    os << "ply\nformat ascii 1.0\ncomment nav4d visual fixed points, world frame " << to_string(settings.frame)
       << ", zeta = c (t - t0), c = " << fmt_num(settings.c) << " m/s\n"
       << "element vertex " << landmarks.size() << "\n"
       << "property double x\nproperty double y\nproperty double z\nproperty double zeta_first\n"
       << "property double zeta_last\nproperty double sigma\nproperty int id\nproperty int sightings\n"
       << "end_header\n";
    os << std::setprecision(10);
    for (const auto& l : landmarks) {
      const Eigen::Vector3d p = r_fe * l.p_world;
      os << p.x() << ' ' << p.y() << ' ' << p.z() << ' '
         << settings.c * static_cast<double>(l.first_t_ns - t0_ns) * 1e-9 << ' '
         << settings.c * static_cast<double>(l.last_t_ns - t0_ns) * 1e-9 << ' '
         << std::sqrt(std::max(0.0, l.cov.trace())) << ' ' << l.id << ' ' << l.sightings << '\n';
    }
  });
}

void write_json(const fs::path& file, const json& j) {
  write_file_atomically(file, [&](std::ostream& os) { os << j.dump(2) << '\n'; });
}

json read_json(const fs::path& file) {
  std::ifstream in(file);
  if (!in) throw IoError("cannot open '" + file.string() + "'");
  try {
    return json::parse(in);
  } catch (const json::parse_error& e) {
    throw ParseError(file.string(), 0, "", std::string("invalid JSON: ") + e.what());
  }
}

RunResult run(const RunOptions& options) {
  const auto t_start = std::chrono::steady_clock::now();
  options.settings.validate();
  if (options.report) (void)viz::pdf_creation_date();  // a malformed SOURCE_DATE_EPOCH stops here
  imu::Recording rec;
  if (options.recording) {
    rec = io::read_recording(*options.recording, options.read);
  } else {
    rec = options.default_motion ? sim::simulate_motion(*options.default_motion)
                                 : sim::simulate_walk(options.default_walk);
  }
  // The stereo rig of an ASL folder, if it has one.
  std::optional<fs::path> stereo_root;
  if (options.recording && rec.format == "asl" && fs::is_directory(*options.recording)) {
    try {
      stereo_root = io::find_stereo_root(*options.recording);
    } catch (const IoError&) {
    }
  }
  if (options.groundtruth) rec.truth = read_groundtruth(*options.groundtruth, options.groundtruth_frame, stereo_root);
  const auto t_read = std::chrono::steady_clock::now();
  ensure_directory(options.out_dir);
  std::optional<vio::VioResult> visual;
  if (options.vision && stereo_root) {
    vio::VioSettings vs = options.vio;
    vs.camera_time_offset_s = options.camera_time_offset_s;
    visual = vio::run_visual_inertial(rec, *stereo_root, options.settings, vs, options.smooth, options.progress);
  } else if (options.vision && !options.recording && options.default_motion) {
    visual = vio::run_visual_inertial(rec, simulated_sequence(rec, *options.default_motion), options.settings,
                                      options.vio, options.smooth, options.progress);
  }
  const imu::Trajectory4D traj = visual ? std::move(visual->trajectory)
                                        : imu::run_positioning(rec, options.settings, options.smooth, options.progress);
  const auto t_est = std::chrono::steady_clock::now();

  RunResult r;
  r.trajectory_tum = options.out_dir / "trajectory.tum";
  r.trajectory4d_csv = options.out_dir / "trajectory4d.csv";
  r.summary_json = options.out_dir / "summary.json";
  // The output files are written on their own threads while the summary and the scores are made.
  // Everything a writer thread reads is declared before `writes`, whose futures wait for their
  // threads when destroyed, also when an exception unwinds this function.
  const StampedTrajectory est = io::to_stamped(traj.poses);
  StampedTrajectory gt_all;  // ground truth, all samples, in the output frame
  std::vector<bool> scored;
  StampedTrajectory gt;  // ground truth with position and orientation
  std::vector<std::future<void>> writes;
  writes.push_back(std::async(std::launch::async, [&] { io::write_tum(r.trajectory_tum, est); }));
  writes.push_back(std::async(std::launch::async, [&] { io::write_trajectory4d(r.trajectory4d_csv, traj.poses); }));

  const auto& p = traj.poses;
  double distance = 0.0;
  double top_speed = 0.0;
  double top_speed_t = 0.0;
  double gmin = p.empty() ? 1.0 : p.front().gamma;
  double gmax = gmin;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (i > 0) distance += (p[i].p - p[i - 1].p).norm();
    if (p[i].speed > top_speed) {
      top_speed = p[i].speed;
      top_speed_t = static_cast<double>(p[i].t_ns - p.front().t_ns) * 1e-9;
    }
    gmin = std::min(gmin, p[i].gamma);
    gmax = std::max(gmax, p[i].gamma);
  }
  const auto& st = traj.stats;
  const double duration = p.size() > 1 ? static_cast<double>(p.back().t_ns - p.front().t_ns) * 1e-9 : 0.0;
  json summary = {
      {"nav4d_version", version()},
      {"recording",
       {{"source", rec.source},
        {"format", rec.format},
        {"imu_rate_hz", traj.stats.imu_rate_hz},
        {"imu_samples", rec.imu.size()},
        {"mag_samples", rec.mag.size()},
        {"truth_samples", rec.truth.size()}}},
      {"duration_s", duration},
      {"samples", p.size()},
      {"distance_m", distance},
      {"top_speed_mps", top_speed},
      {"top_speed_t_s", top_speed_t},
      {"gamma_min", gmin},
      {"gamma_max", gmax},
      {"share_at_rest", p.empty() ? 0.0 : static_cast<double>(st.rest_samples) / static_cast<double>(p.size())},
      {"repairs",
       {{"exact_duplicates_dropped", rec.repairs.exact_duplicates_dropped},
        {"gaps", rec.repairs.gaps},
        {"longest_gap_s", rec.repairs.longest_gap_s},
        {"mag_samples_dropped", rec.repairs.mag_samples_dropped},
        {"junk_rows_skipped", rec.repairs.junk_rows_skipped}}},
      {"rejected",
       {{"zupt_rejected", st.zupt_rejected},
        {"zupt_forced", st.zupt_forced},
        {"accel_rejected", st.accel_rejected},
        {"mag_rejected", st.mag_rejected},
        {"superluminal_clamped", st.superluminal_clamped}}},
      {"updates", {{"zupt", st.zupt_updates}, {"gravity", st.gravity_updates}, {"mag_used", st.mag_used}}},
      {"alignment",
       {{"accel_std_mps2", st.align_accel_std},
        {"gyro_std_radps", st.align_gyro_std},
        {"stationary", st.align_stationary},
        {"noise_source", st.noise_source},
        {"magnetometer", st.mag_available && options.settings.use_mag}}},
      {"settings", settings_json(options.settings, options.smooth)},
      {"smoothed", traj.smoothed},
  };
  if (visual) {
    const auto& vs = visual->stats;
    const double t0 = static_cast<double>(rec.imu.front().t_ns) * 1e-9;
    r.landmarks_ply = options.out_dir / "landmarks.ply";
    write_landmarks_ply(*r.landmarks_ply, visual->landmarks, options.settings, rec.imu.front().t_ns);
    summary["vio"] = {
        {"frames", vs.frames},
        {"frames_used", vs.frames_used},
        {"frames_unreadable", vs.frames_unreadable},
        {"frames_unmatched", vs.frames_unmatched},
        {"median_tracks_per_frame", vs.median_tracks},
        {"median_stereo_matches_per_frame", vs.median_stereo},
        {"tracks_lost", vs.lost},
        {"rejected_ransac", vs.rejected_ransac},
        {"rejected_gate", vs.gated},
        {"landmarks", vs.landmarks},
        {"anchors", vs.anchors},
        {"initialisation", vs.initialisation},
        {"initialised_t_s", vs.initialised_t_s},
        {"camera_time_offset_s", vs.time_offset_s},
        {"ms_per_frame_median", vs.ms_per_frame_median},
        {"ms_stages_median",
         {{"pyramid", vs.ms_pyramid},
          {"temporal", vs.ms_temporal},
          {"detect", vs.ms_detect},
          {"stereo", vs.ms_stereo},
          {"update", vs.ms_update}}},
        {"span_s",
         {static_cast<double>(vs.first_frame_t_ns) * 1e-9 - t0, static_cast<double>(vs.last_frame_t_ns) * 1e-9 - t0}}};
  }
  // Ground truth present (simulated, EuRoC, BROAD): write it next to the estimate and score it.
  if (!rec.truth.empty()) {
    const bool sim_truth = rec.format == "simulated";
    const Eigen::Matrix3d r_fe = rotation_from_enu(options.settings.frame);
    reserve_large(gt_all, rec.truth.size());
    reserve_large(gt, rec.truth.size());
    scored.reserve(rec.truth.size());
    for (const auto& g : rec.truth) {
      StampedPose sp{g.t_ns, g.p_world, g.q_world_body};
      // Simulated and BROAD references are ENU: express them in the output frame.
      if (sim_truth || rec.format == "broad") {
        sp.p = r_fe * g.p_world;
        sp.q = Eigen::Quaterniond(r_fe * g.q_world_body.toRotationMatrix());
      }
      gt_all.push_back(sp);
      scored.push_back(g.scored && g.orientation_valid);
      if (g.position_valid && g.orientation_valid) gt.push_back(sp);
    }
    json acc;
    if (gt.size() >= 3) {
      r.groundtruth_tum = options.out_dir / "groundtruth.tum";
      writes.push_back(std::async(std::launch::async, [&] { io::write_tum(*r.groundtruth_tum, gt); }));
    }
    if (gt.size() >= 3 && options.settings.mode == imu::EstimatorMode::kIns) {
      try {
        acc = to_json(eval::evaluate(gt, est, eval::Alignment::kSe3, 1.0, 0.003));
        const auto py = eval::evaluate(gt, est, eval::Alignment::kPosYaw, 1.0, 0.003);
        acc["ate_posyaw_m"] = stats_json(py.ate_m);
        acc["ate_posyaw_percent_of_distance"] = py.ate_percent_of_distance();
        const auto dr = eval::drift_errors(gt, est, {1.0, 2.0, 5.0}, 0.003);
        for (const auto& [d, seg] : dr.rpe_percent) {
          if (seg.count > 0) acc["rpe_percent_by_distance"][fmt_num(d) + "m"] = stats_json(seg);
        }
        acc["end_drift_percent_of_distance"] = dr.end_drift_percent;
      } catch (const InvalidArgument& e) {
        acc["error"] = e.what();
      }
    }
    try {
      const auto oe = eval::orientation_errors(gt_all, scored, est, 0.002);
      acc["orientation_deg"] = {{"total_rmse", oe.total_deg.rmse},
                                {"heading_rmse", oe.heading_deg.rmse},
                                {"inclination_rmse", oe.inclination_deg.rmse},
                                {"scored_samples", oe.total_deg.count}};
    } catch (const InvalidArgument& e) {
      acc["orientation_error"] = e.what();
    }
    summary["accuracy"] = acc;
  }
  for (auto& w : writes) {
    if (w.valid()) w.get();
  }
  // The built-in default also shows depth: a rendered stereo pair of the simulator's scene.
  if (!options.recording && options.default_stereo && !options.default_motion) {
    summary["stereo"] = simulated_stereo(options.out_dir / "stereo");
    PerceptionOptions po;
    po.settings.c = options.settings.c;
    summary["perception"] = perceive_simulated(rec, traj.poses, options.out_dir / "perception", po);
  } else if (options.perception && stereo_root) {
    // A recording with stereo cameras: depth, dynamic depth and sensor maps, the 4D cloud.
    {
      PerceptionOptions po;
      po.settings.c = options.settings.c;
      po.time_offset_s = options.camera_time_offset_s;
      summary["perception"] = perceive_asl(*options.recording, traj.poses, options.out_dir / "perception", po);
    }
  }
  const auto t_end = std::chrono::steady_clock::now();
  const auto ms = [](auto a, auto b) { return std::chrono::duration<double, std::milli>(b - a).count(); };
  summary["timing_ms"] = {{"read", ms(t_start, t_read)},
                          {"estimate", ms(t_read, t_est)},
                          {"write", ms(t_est, t_end)},
                          {"total", ms(t_start, t_end)}};
  write_json(r.summary_json, summary);
  r.summary = std::move(summary);
  if (options.report) r.report_html = report(options.out_dir, traj.poses, r.summary);
  return r;
}

fs::path simulate(const SimulateOptions& options) {
  std::error_code ec;
  if (!options.force && fs::is_directory(options.out_dir, ec) && !fs::is_empty(options.out_dir, ec)) {
    throw InvalidArgument("output folder '" + options.out_dir.string() +
                          "' is not empty: a recording there would be overwritten in part; choose an empty or new "
                          "folder, or pass --force");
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

json to_json(const eval::TrajectoryErrors& e) {
  return {{"alignment", eval::to_string(e.alignment)},
          {"matched_poses", e.matched},
          {"gt_length_m", e.gt_length_m},
          {"scale", e.transform.s},
          {"ate_m", stats_json(e.ate_m)},
          {"ate_percent_of_distance", e.ate_percent_of_distance()},
          {"ate_rot_deg", stats_json(e.ate_rot_deg)},
          {"rpe_delta_s", e.rpe_delta_s},
          {"rpe_trans_m", stats_json(e.rpe_trans_m)},
          {"rpe_rot_deg", stats_json(e.rpe_rot_deg)}};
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
