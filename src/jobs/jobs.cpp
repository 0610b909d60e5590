/// @file
/// @brief The subcommands' library calls.
#include "nav4d/jobs/jobs.hpp"

#include <chrono>
#include <future>
#include <memory>

#include "nav4d/core/atomic_file.hpp"
#include "nav4d/core/error.hpp"
#include "nav4d/geo/geoid.hpp"
#include "nav4d/io/camera_io.hpp"
#include "nav4d/io/gnss_io.hpp"
#include "nav4d/io/indoor_io.hpp"
#include "nav4d/io/trajectory_io.hpp"
#include "nav4d/jobs/perception_job.hpp"
#include "nav4d/jobs/report_job.hpp"
#include "nav4d/jobs/stereo_job.hpp"
#include "nav4d/runfolder/layout.hpp"
#include "nav4d/runfolder/summary_of.hpp"
#include "nav4d/runfolder/trajectory_folder.hpp"
#include "nav4d/stereo/stereo_sequence.hpp"
#include "nav4d/viz/canvas.hpp"

namespace nav4d::jobs {
namespace fs = std::filesystem;
namespace run_files = runfolder::run_files;
using runfolder::RunSummary;

namespace {

/// The built-in perception renders frames at 2.5 .. 6.5 s: the run keeps its first 10 s.
constexpr std::int64_t kSimulatedPerceptionHeadNs = 10'000'000'000LL;

}  // namespace

RunResult run(const RunOptions& options) {
  const auto t_start = std::chrono::steady_clock::now();
  options.settings.validate();
  if (options.report) (void)viz::pdf_creation_date();  // a malformed SOURCE_DATE_EPOCH stops here
  options.gnss.validate();
  // The recording: the built-in walk is generated and an ASL folder or a CSV log read as the run
  // goes, unless a reference needs all of it at once (cameras, GNSS, a truth file); other formats
  // are read whole.
  std::unique_ptr<imu::RecordingSource> stream;
  imu::Recording rec;
  std::optional<io::IndoorTrace> trace;  // an indoor phone walk (docs/indoor.md)
  std::optional<fs::path> stereo_root;   // the stereo rig of an ASL folder, if it has one
  const bool whole = options.groundtruth || options.gnss_file;
  if (options.recording) {
    io::ReadOptions read = options.read;
    if (options.gnss.origin) read.datum = options.gnss.origin;
    const fs::path& path = *options.recording;
    const bool folder = fs::is_directory(path);
    if (folder) stereo_root = io::stereo_root_of(path);
    if (folder && !stereo_root && (options.vision || options.perception)) {
      // One camera is not a stereo rig: say so rather than run on the IMU alone.
      for (const fs::path& cand : {path / "mav0", path}) {
        for (const auto& [have, missing] : {std::pair{"cam0", "cam1"}, std::pair{"cam1", "cam0"}}) {
          if (fs::is_directory(cand / have)) {
            throw DataError("'" + cand.string() + "' has " + have + "/ but no " + missing +
                            "/: the visual fixed points and the perception need a stereo pair; run with --no-vision "
                            "--no-perception for the IMU alone");
          }
        }
      }
    }
    if (!folder && io::is_indoor_trace(path)) {
      trace = io::read_indoor_trace(path);
      rec = trace->rec;
    } else if (folder && !whole && !io::find_comma_segment(path) &&
               !(stereo_root && (options.vision || options.perception))) {
      // The head read now: a recording that fails its checks leaves no output folder behind.
      stream = std::make_unique<imu::PeekedSource>(std::make_unique<io::AslSource>(path, read));
    } else if (!folder && !whole && io::is_csv_log(path)) {
      stream = std::make_unique<imu::PeekedSource>(std::make_unique<io::CsvLogSource>(path, read));
    } else if (!folder && !whole && io::is_broad_trial(path)) {
      stream = std::make_unique<imu::PeekedSource>(std::make_unique<io::BroadSource>(path, read));
    } else {
      rec = io::read_recording(path, read);
    }
  } else if (options.default_motion) {
    rec = sim::simulate_motion(*options.default_motion);
  } else if (whole) {
    rec = sim::simulate_walk(options.default_walk);
  } else {
    stream = std::make_unique<sim::WalkSource>(options.default_walk);
  }
  if (!stream && rec.format != imu::RecordingFormat::kAsl) stereo_root.reset();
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
  std::shared_ptr<const geo::GeoidGrid> geoid;
  if (options.geoid) {
    if (!options.use_gnss || rec.gnss.size() < 2) {
      throw InvalidArgument("--geoid gives the heights of the GNSS track files, but this run has no GNSS fixes" +
                            std::string(options.use_gnss ? "" : " (--no-gnss)"));
    }
    geoid = std::make_shared<const geo::GeoidGrid>(geo::GeoidGrid::read_gtx(*options.geoid));
  }
  const auto t_read = std::chrono::steady_clock::now();
  // The perception of a recording with stereo cameras needs the poses over the frames' span; its
  // pairs are read and matched meanwhile.
  const bool asl_perception = options.perception && stereo_root.has_value();
  PerceptionOptions po;
  po.settings.c = options.settings.c;
  po.time_offset_s = options.camera_time_offset_s;
  // The VIO's reader hands each pair it decodes to the perception's.
  const auto shared =
      asl_perception && options.vision ? std::make_shared<stereo::SharedPairs>(po.shared_pairs) : nullptr;
  std::optional<AslPerception> perception;
  if (asl_perception) perception.emplace(*options.recording, po, shared);
  ensure_directory(options.out_dir);
  // References that need the whole recording (visual fixed points, GNSS, an indoor walk) run on it
  // in memory; IMU-only positioning runs chunk by chunk.
  std::optional<vio::VioResult> visual;
  vio::VioSettings vs = options.vio;
  vs.camera_time_offset_s = options.camera_time_offset_s;
  if (options.vision && stereo_root) {
    visual = vio::run_visual_inertial(rec, stereo::asl_sequence(*stereo_root, shared), options.settings, vs,
                                      options.smooth, options.progress);
  } else if (options.vision && !options.recording && options.default_motion) {
    visual = vio::run_visual_inertial(rec, sim::motion_stereo_sequence(rec, *options.default_motion), options.settings,
                                      vs, options.smooth, options.progress);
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
  if (!stream && !visual && !indoors && options.use_gnss && rec.gnss.size() >= 2) {
    geo_ref = gnss::run_gnss_inertial(rec, options.settings, options.gnss, options.smooth, options.progress);
  }
  if (geoid && !geo_ref) {
    throw InvalidArgument(
        "--geoid gives the heights of the GNSS track files, but this run does not use its GNSS "
        "fixes (the cameras or the indoor walk are its reference)");
  }
  std::optional<imu::Trajectory4D> traj;  // a run on the whole recording
  if (visual) {
    traj = std::move(visual->trajectory);
  } else if (geo_ref) {
    traj = std::move(geo_ref->trajectory);
  } else if (indoors) {
    traj = imu::Trajectory4D{std::move(indoors->poses), indoors->attitude_stats, false};
  }
  const bool simulated_perception = !options.recording && options.default_stereo && !options.default_motion;

  RunResult r;
  r.trajectory_tum = options.out_dir / run_files::kTrajectoryTum;
  r.trajectory4d_csv = options.out_dir / run_files::kTrajectory4d;
  r.summary_json = options.out_dir / run_files::kSummary;
  runfolder::TrajectoryFolderOptions fo;
  fo.frame = options.settings.frame;
  fo.keep_poses = !traj && (options.keep_poses || asl_perception);  // a whole-recording run has them already
  fo.head_ns = simulated_perception ? kSimulatedPerceptionHeadNs : 0;
  fo.truth_frame = stream ? stream->info().truth_frame : rec.truth_frame;
  runfolder::TrajectoryFolder folder(options.out_dir, fo);
  // The built-in input's stereo pair needs nothing of the run, and its perception only the head
  // of the trajectory: each runs on a thread of its own beside the positioning, the perception
  // from the moment the head is there (or after the run, if the walk is shorter).
  std::future<nlohmann::json> stereo_view, perceived;
  if (simulated_perception) {
    stereo_view =
        std::async(std::launch::async, [dir = options.out_dir / run_files::kStereo] { return simulated_stereo(dir); });
  }
  const auto perceive_head = [&] {
    imu::Recording head;
    head.truth = folder.head_truth();
    return std::async(std::launch::async, [head = std::move(head), poses = folder.head_poses(),
                                           dir = options.out_dir / run_files::kPerception,
                                           po] { return perceive_simulated(head, poses, dir, po); });
  };
  const imu::Recording* info = &rec;  // the recording's description (a stream's samples are counted, not kept)
  std::unique_ptr<imu::RecordingSource> source;
  runfolder::SampleCounts counts;
  imu::PositionerStats stats;
  bool smoothed = false;
  if (traj) {
    folder.add_truth(rec.truth);
    folder.add_poses(traj->poses);
    counts = {rec.imu.size(), rec.mag.size(), rec.truth.size()};
    stats = traj->stats;
    smoothed = traj->smoothed;
  } else {
    // A stream's next chunk is read or generated while the positioner works on the current one.
    source = stream ? std::make_unique<imu::ReadAheadSource>(std::move(stream))
                    : std::unique_ptr<imu::RecordingSource>(std::make_unique<imu::MemorySource>(std::move(rec)));
    imu::StreamSinks sinks;
    sinks.chunk = [&](const imu::Recording& chunk) { folder.add_truth(chunk.truth); };
    sinks.poses = [&](const std::vector<imu::Pose4D>& poses) {
      folder.add_poses(poses);
      if (simulated_perception && !perceived.valid() && folder.head_complete()) perceived = perceive_head();
    };
    const imu::StreamRun run = imu::run_positioning(*source, options.settings, options.smooth, sinks, options.progress);
    info = &source->info();
    counts = {run.imu_samples, run.mag_samples, run.truth_samples};
    stats = run.stats;
    smoothed = run.smoothed;
  }
  const auto t_est = std::chrono::steady_clock::now();
  r.groundtruth_tum = folder.commit();
  // Ground truth present (simulated, EuRoC, BROAD): scored. The samples kept for the score and the
  // pictures are freed before the perception and pictures need their memory.
  // Visual fixed points alone give the world's yaw of the first camera, not north: the heading
  // is scored after its constant offset to the truth is removed.
  const std::optional<eval::RunAccuracy> score =
      folder.score(options.settings.mode == imu::EstimatorMode::kIns, visual.has_value());
  const std::vector<imu::Pose4D> picture_poses = options.report ? folder.picture_poses() : std::vector<imu::Pose4D>{};
  folder.release();
  RunSummary summary = runfolder::summary_of(*info, counts, folder.figures(), folder.poses(), stats, smoothed,
                                             options.settings, options.smooth);
  if (visual) {
    r.landmarks_ply = options.out_dir / run_files::kLandmarks;
    vio::write_landmarks_ply(*r.landmarks_ply, visual->landmarks, options.settings, rec.imu.front().t_ns);
    summary.vio = runfolder::vio_info(visual->stats, rec.imu.front().t_ns);
  }
  if (geo_ref) {
    r.geodetic_csv = runfolder::write_gnss_files(options.out_dir, traj->poses, options.settings.frame, *geo_ref,
                                                 "nav4d: " + rec.source, geoid);
    summary.gnss = runfolder::gnss_info(*geo_ref, rec, *traj, options.settings.frame, options.gnss.outages);
    if (geoid) {
      summary.gnss->heights = "track.kml and track.gpx: above the geoid of " + geoid->file().string() +
                              "; trajectory_geodetic.csv and track.geojson: ellipsoidal (WGS84)";
    }
  }
  if (indoors && indoors->map && options.report) {
    ensure_directory(options.out_dir / run_files::kPictures);
    indoor::write_run_map_picture(*indoors, traj->poses,
                                  options.out_dir / run_files::kPictures / runfolder::picture_files::kMagmap);
  }
  if (indoors) {
    summary.indoor = runfolder::indoor_info(*indoors, {options.floor_dir, options.magmap, options.localise.particles});
  }
  if (score) {
    summary.accuracy = runfolder::accuracy_info(*score);
    if (folder.score_grid_s() > 0) summary.accuracy->scored_every_s = folder.score_grid_s();
  }
  // The built-in default also shows depth: a rendered stereo pair of the simulator's scene.
  if (simulated_perception) {
    summary.stereo = stereo_view.get();
    summary.perception = (perceived.valid() ? perceived : perceived = perceive_head()).get();
  } else if (asl_perception) {
    // A recording with stereo cameras: depth, dynamic depth and sensor maps, the 4D cloud.
    if (visual) po.time_offset_s = visual->stats.time_offset_s;  // estimated or given
    summary.perception =
        perception->run(traj ? traj->poses : folder.all_poses(), options.out_dir / run_files::kPerception, po);
  }
  const auto t_end = std::chrono::steady_clock::now();
  const auto ms = [](auto a, auto b) { return std::chrono::duration<double, std::milli>(b - a).count(); };
  summary.timing = {ms(t_start, t_read), ms(t_read, t_est), ms(t_est, t_end), ms(t_start, t_end)};
  write_json(r.summary_json, runfolder::to_json(summary));
  r.summary = std::move(summary);
  if (options.report) r.report_html = report(options.out_dir, picture_poses, r.summary);
  if (options.keep_poses) r.poses = traj ? std::move(traj->poses) : std::move(folder.all_poses());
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
  // The walk is generated and written chunk by chunk: a day-long recording in bounded memory.
  sim::WalkSource source(options.walk);
  io::AslWriter writer(options.out_dir, source.info());
  imu::Recording chunk;
  while (source.next(chunk)) writer.add(chunk);
  writer.commit();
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
