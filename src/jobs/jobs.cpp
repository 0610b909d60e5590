/// @file
/// @brief The subcommands' library calls.
#include "nav4d/jobs/jobs.hpp"

#include <chrono>
#include <future>

#include "nav4d/core/atomic_file.hpp"
#include "nav4d/core/error.hpp"
#include "nav4d/io/camera_io.hpp"
#include "nav4d/io/gnss_io.hpp"
#include "nav4d/io/indoor_io.hpp"
#include "nav4d/io/trajectory_io.hpp"
#include "nav4d/jobs/perception_job.hpp"
#include "nav4d/jobs/report_job.hpp"
#include "nav4d/jobs/stereo_job.hpp"
#include "nav4d/runfolder/layout.hpp"
#include "nav4d/runfolder/summary_of.hpp"
#include "nav4d/viz/canvas.hpp"

namespace nav4d::jobs {
namespace fs = std::filesystem;
namespace run_files = runfolder::run_files;
using runfolder::RunSummary;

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
  if (options.recording && rec.format == imu::RecordingFormat::kAsl)
    stereo_root = io::stereo_root_of(*options.recording);
  if ((options.floor_dir || options.magmap) && !trace) {
    throw InvalidArgument(
        "--floor and --magmap are for indoor phone walks (traces of the Indoor Location Competition "
        "format, docs/indoor.md); '" +
        (options.recording ? options.recording->string() : std::string("the built-in input")) + "' is not one");
  }
  if (options.groundtruth) {
    rec.truth = io::read_truth(*options.groundtruth, options.groundtruth_frame, stereo_root);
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

  RunSummary summary = runfolder::summary_of(rec, traj, options.settings, options.smooth);
  if (visual) {
    r.landmarks_ply = options.out_dir / run_files::kLandmarks;
    vio::write_landmarks_ply(*r.landmarks_ply, visual->landmarks, options.settings, rec.imu.front().t_ns);
    summary.vio = runfolder::vio_info(visual->stats, rec.imu.front().t_ns);
  }
  if (geo_ref) {
    r.geodetic_csv = runfolder::write_gnss_files(options.out_dir, traj.poses, options.settings.frame, *geo_ref,
                                                 "nav4d: " + rec.source);
    summary.gnss = runfolder::gnss_info(*geo_ref, rec, traj, options.settings.frame, options.gnss.outages);
  }
  if (indoors) {
    summary.indoor = runfolder::indoor_info(*indoors, {options.floor_dir, options.magmap, options.localise.particles});
  }
  // Ground truth present (simulated, EuRoC, BROAD): write it next to the estimate and score it.
  if (!rec.truth.empty()) {
    ref = imu::reference_trajectory(rec, options.settings.frame);
    if (ref.complete.size() >= 3) {
      r.groundtruth_tum = options.out_dir / run_files::kGroundTruthTum;
      writes.push_back(std::async(std::launch::async, [&] { io::write_tum(*r.groundtruth_tum, ref.complete); }));
    }
    summary.accuracy =
        runfolder::accuracy_info(eval::score_run(ref, est, options.settings.mode == imu::EstimatorMode::kIns));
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
  write_json(r.summary_json, runfolder::to_json(summary));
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
  if (options.json_out) write_json(*options.json_out, runfolder::to_json(e));
  return e;
}

}  // namespace nav4d::jobs
