/// @file
/// @brief `nav4d run`: the main job.
#include <iostream>
#include <limits>
#include <memory>
#include <optional>
#include <vector>

#include "commands.hpp"
#include "nav4d/core/error.hpp"
#include "nav4d/core/frames.hpp"
#include "nav4d/core/parse.hpp"
#include "nav4d/geo/geodesy.hpp"
#include "nav4d/jobs/jobs.hpp"
#include "progress.hpp"

namespace nav4d::cli {

void add_run(CLI::App& app, Registry& registry) {
  struct Args {
    std::string recording;
    std::string out = "nav4d-out";
    std::optional<double> rate;
    bool smooth = false;
    bool quiet = false;
    bool no_report = false;
    bool no_perception = false;
    double camera_offset = 0.0;
    bool no_vision = false;
    std::string groundtruth;
    bool no_mag = false;
    double align_s = 1.0;
    std::uint64_t seed = 1;
    double duration = 120.0;
    std::string motion = "walk";
    std::string preset = "default";
    std::optional<double> zupt_window, zupt_threshold;  // unset: the preset's
    std::string gnss_file, origin, lever, geoid;
    std::vector<std::string> outages;
    double gnss_latency = std::numeric_limits<double>::quiet_NaN();
    bool no_gnss = false, no_speed = false;
    std::string floor, magmap;
  };
  auto a = std::make_shared<Args>();
  // The library's options, bound directly where the CLI spells a library value.
  auto opt = std::make_shared<jobs::RunOptions>();
  CLI::App* sub =
      app.add_subcommand("run", "4D positioning of an IMU recording: trajectory.tum, trajectory4d.csv, summary.json");
  sub->add_option("recording", a->recording,
                  "ASL/EuRoC folder, CSV log, BROAD .hdf5, comma2k19 segment or indoor phone walk (default: the "
                  "built-in simulated walk)");
  sub->add_option("--out", a->out, "output folder")->capture_default_str();
  sub->add_option("--c", opt->settings.c, "speed of light in m/s (the paper's unit reduction: 1; SI: 299792458)")
      ->capture_default_str();
  add_enum_option(sub, "--tau", opt->settings.tau, spacetime::kTauReadingNames,
                  "reading of tau_Gamma in Eqs. 8 and 11");
  add_enum_option(sub, "--superluminal", opt->settings.superluminal, imu::kSuperluminalPolicyNames,
                  "at |v| >= c: stop with an error, or saturate and flag");
  add_enum_option(sub, "--frame", opt->settings.frame, kWorldFrameNames, "world frame");
  add_enum_option(sub, "--mode", opt->settings.mode, imu::kEstimatorModeNames,
                  "ins: position with zero-velocity updates; ahrs: orientation only");
  sub->add_option("--rate", a->rate, "sample rate in Hz for CSV logs without a time column");
  sub->add_option("--align-s", a->align_s, "length of the stationary start used for alignment, s")
      ->capture_default_str();
  sub->add_option("--max-gap", opt->settings.max_gap_s,
                  "IMU gaps longer than this (s) are not integrated across: the velocity is reset to unknown "
                  "(inf: integrate across every gap)")
      ->capture_default_str();
  sub->add_flag("--no-mag", a->no_mag, "ignore the magnetometer (6-axis)");
  sub->add_option("--preset", a->preset, "detector preset: default or foot (foot-mounted IMU)")
      ->check(CLI::IsMember({"default", "foot"}))
      ->capture_default_str();
  sub->add_option("--zupt-window", a->zupt_window, "stationary detector window, s (default 0.2)");
  sub->add_option("--zupt-threshold", a->zupt_threshold,
                  "stationary detector threshold in units of its at-rest value (default 2.5)");
  sub->add_flag("--smooth", a->smooth, "add an offline backward (RTS) smoothing pass");
  sub->add_flag("--quiet", a->quiet, "no progress bar");
  sub->add_flag("--no-report", a->no_report, "do not draw pictures/ and report.html");
  sub->add_flag("--no-perception", a->no_perception, "skip stereo perception (default input or ASL cameras)");
  sub->add_option("--camera-offset", a->camera_offset, "camera time offset: t_imu = t_camera + S, seconds")
      ->capture_default_str();
  sub->add_flag("--estimate-camera-offset", opt->vio.estimate_time_offset,
                "estimate the camera time offset online, starting from --camera-offset (reported in summary.json)");
  sub->add_flag(
      "--warm-start", opt->vio.warm_start,
      "with cameras: start the filter from --groundtruth at the first frame (separates the start from drift)");
  sub->add_flag("--no-vision", a->no_vision,
                "ASL recordings with cam0/cam1: IMU only (by default the cameras are visual fixed points)");
  sub->add_option("--groundtruth", a->groundtruth,
                  "score against this file: TUM, EuRoC csv or the ORB-SLAM3 camera file (ns stamps)");
  add_enum_option(sub, "--groundtruth-frame", opt->groundtruth_frame, io::kGroundTruthFrameNames,
                  "whose poses the ground truth holds: the body (IMU) or cam0");
  sub->add_option("--seed", a->seed, "seed of the built-in simulated walk")->capture_default_str();
  sub->add_option("--duration", a->duration, "duration of the built-in simulated walk, s")->capture_default_str();
  sub->add_option("--motion", a->motion,
                  "built-in input: walk (with stops), handheld or drone (never stopping, stereo camera at 20 Hz)")
      ->check(CLI::IsMember({"walk", "handheld", "drone"}))
      ->capture_default_str();
  sub->add_option("--gnss", a->gnss_file,
                  "GNSS fixes to add (CSV with t_s,lat_deg,lon_deg,h_m[,sigma_h_m,...] or NMEA 0183), on the "
                  "recording's clock; comma2k19 segments bring their own");
  sub->add_option("--nmea-clock-offset", opt->nmea_utc_to_clock_s,
                  "NMEA fixes: recording clock = UTC time of day + S, seconds");
  sub->add_option("--gnss-latency", a->gnss_latency,
                  "fix latency (arrival - measurement), s; default: --gnss-latency-from");
  add_enum_option(sub, "--gnss-latency-from", opt->gnss.latency_mode, gnss::kLatencyModeNames,
                  "without --gnss-latency: the log's fix epochs (estimated where it has none) or an estimate from "
                  "the innovations");
  sub->add_option("--gnss-lever", a->lever, "GNSS antenna in the body frame, X,Y,Z metres");
  sub->add_option("--gnss-outage", a->outages, "drop fixes in START:DURATION seconds after the start (repeatable)");
  sub->add_option("--origin", a->origin, "datum of the ENU world frame, LAT,LON,H (default: the first fix)");
  sub->add_option("--geoid", a->geoid,
                  "geoid grid (GTX, e.g. /usr/share/proj/egm96_15.gtx from proj-data): track.kml and track.gpx "
                  "heights above it instead of the WGS84 ellipsoid");
  sub->add_flag("--no-gnss", a->no_gnss, "ignore GNSS fixes (IMU only)");
  sub->add_flag("--no-speed", a->no_speed, "ignore the vehicle speed (CAN) of a recording");
  sub->add_option("--floor", a->floor, "indoor walks: the floor folder (floor_info.json, floor_image.png)");
  sub->add_option("--magmap", a->magmap, "indoor walks: a magnetic map of nav4d magmap build to localise on");
  sub->add_option("--particles", opt->localise.particles, "indoor walks with --magmap: particles")
      ->capture_default_str();
  registry.add(sub, [a, opt] {
    jobs::RunOptions o = *opt;
    if (a->preset == "foot") o.settings = imu::foot_mounted_settings(o.settings);
    if (a->zupt_window) o.settings.stationary.window_s = *a->zupt_window;  // checked by the settings' validate()
    if (a->zupt_threshold) o.settings.stationary.threshold = *a->zupt_threshold;
    if (!a->recording.empty()) o.recording = a->recording;
    o.out_dir = a->out;
    o.settings.use_mag = !a->no_mag;
    o.settings.align_s = a->align_s;
    o.read.rate_hz = a->rate;  // checked by the reader
    o.default_walk.seed = a->seed;
    o.default_walk.duration_s = a->duration;
    o.default_motion = motion_from(a->motion, a->seed, a->duration);
    o.smooth = a->smooth;
    o.progress = make_progress("nav4d run", a->quiet);
    o.report = !a->no_report;
    o.perception = !a->no_perception;
    o.default_stereo = !a->no_perception;
    o.camera_time_offset_s = a->camera_offset;
    o.vision = !a->no_vision;
    if (!a->groundtruth.empty()) o.groundtruth = a->groundtruth;
    if (!a->gnss_file.empty()) o.gnss_file = a->gnss_file;
    if (!std::isnan(a->gnss_latency)) o.gnss.latency_s = a->gnss_latency;
    if (!a->origin.empty()) o.gnss.origin = geo::parse_geodetic(a->origin);
    if (!a->geoid.empty()) o.geoid = a->geoid;
    if (!a->lever.empty()) {
      const auto l = parse_number_list(a->lever, 3, "--gnss-lever");
      o.gnss.lever_arm_m = {l[0], l[1], l[2]};
    }
    for (const auto& t : a->outages) o.gnss.outages.push_back(gnss::parse_outage(t));
    if (!a->floor.empty()) o.floor_dir = a->floor;
    if (!a->magmap.empty()) o.magmap = a->magmap;
    o.use_gnss = !a->no_gnss;
    o.gnss.use_speed = !a->no_speed;
    o.keep_poses = false;  // the files hold them: memory stays bounded however long the recording
    const jobs::RunResult r = jobs::run(o);
    const auto& s = r.summary;
    for (const auto& w : s.warnings) std::cerr << "nav4d: warning: " << w << "\n";
    if (!a->quiet) {
      std::cout << "recording: " << s.recording.source << "\n"
                << "samples: " << s.samples << ", duration " << s.duration_s << " s, distance " << s.distance_m
                << " m, top speed " << s.top_speed_mps << " m/s, Gamma " << s.gamma_min << " .. " << s.gamma_max
                << "\n";
      if (s.gnss) {
        std::cout << "GNSS: " << s.gnss->used << " of " << s.gnss->fixes << " fixes used, latency " << s.gnss->latency_s
                  << " s (" << s.gnss->latency_source << ")";
        if (s.gnss->horizontal_median_m) {
          std::cout << "; horizontal error median " << *s.gnss->horizontal_median_m << " m, p95 "
                    << *s.gnss->horizontal_p95_m << " m";
        }
        std::cout << "\n";
      }
      if (s.vio) {
        std::cout << "vision: " << s.vio->frames_used << " of " << s.vio->frames << " frames, " << s.vio->landmarks
                  << " landmarks; camera time offset " << s.vio->camera_time_offset_s << " s";
        if (s.vio->camera_time_offset_estimated) {
          std::cout << " (estimated online, sigma " << s.vio->camera_time_offset_sigma_s << " s)";
        }
        std::cout << "\n";
      }
      if (s.indoor) {
        std::cout << "indoor: " << s.indoor->method << " from the " << s.indoor->start << ", " << s.indoor->steps
                  << " steps";
        if (s.indoor->mean_error_m) std::cout << "; waypoint error mean " << *s.indoor->mean_error_m << " m";
        if (s.indoor->pdr_mean_error_m) std::cout << " (PDR alone " << *s.indoor->pdr_mean_error_m << " m)";
        std::cout << "\n";
      }
      if (s.accuracy && s.accuracy->se3) {
        std::cout << "ATE (SE3) against ground truth: " << s.accuracy->se3->ate_m.rmse
                  << " m = " << s.accuracy->se3->ate_percent_of_distance() << " % of the distance\n";
      }
    }
    std::cout << "wrote " << r.trajectory_tum.string() << "\n"
              << "wrote " << r.trajectory4d_csv.string() << "\n"
              << "wrote " << r.summary_json.string() << "\n";
    if (r.geodetic_csv) std::cout << "wrote " << r.geodetic_csv->string() << " (and track.geojson, .kml, .gpx)\n";
    if (r.report_html) std::cout << "report: " << r.report_html->string() << "\n";
    return 0;
  });
}

}  // namespace nav4d::cli
