/// @file
/// @brief Visual-inertial positioning on simulated motions that never stop (hand-held and drone,
/// rendered stereo at 20 Hz, EuRoC IMU noise): per seed the ATE after SE(3) alignment as % of the
/// path, the RPE over 5 m segments, the inclination error and the tracking + update time per
/// frame, and the IMU alone from the same start for contrast; then the medians and the worst.
/// With --true-offset S the camera's stamps lag the IMU's clock by S (t_imu = t_camera + S);
/// --estimate-offset estimates it online from 0 (the figure of the offset column), --given-offset
/// applies it as given.
/// Usage: vio_sim [--seeds N] [--first SEED] [--duration S] [--kind handheld|drone|both] [--no-imu-only]
///                [--true-offset S] [--estimate-offset | --given-offset]
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "nav4d/core/error.hpp"
#include "nav4d/core/statistics.hpp"
#include "nav4d/jobs/jobs.hpp"

using namespace nav4d;

namespace {

double median(const std::vector<double>& v) { return nav4d::median(v).value_or(0.0); }

struct Row {
  bool ok = false;
  double ate_pct = 0, rpe5_pct = 0, incl_deg = 0, ms = 0, dist = 0, offset_s = 0, offset_sigma_s = 0;
  std::string error;
};

struct Offsets {
  double true_s = 0.0;
  bool estimate = false, given = false;
};

Row run_one(sim::MotionKind kind, std::uint64_t seed, double duration, bool vision, const std::string& out,
            const Offsets& offsets) {
  jobs::RunOptions o;
  sim::MotionSettings m;
  m.kind = kind;
  m.seed = seed;
  m.duration_s = duration;
  m.camera_time_offset_s = offsets.true_s;
  o.default_motion = m;
  o.vio.estimate_time_offset = offsets.estimate;
  if (offsets.given) o.camera_time_offset_s = offsets.true_s;
  o.vision = vision;
  o.out_dir = out;
  o.settings.c = 299792458.0;
  o.settings.superluminal = imu::SuperluminalPolicy::kClamp;
  o.report = false;
  Row r;
  try {
    const auto s = runfolder::to_json(jobs::run(o).summary);
    const auto& a = s["accuracy"];
    r.ate_pct = a["ate_percent_of_distance"].get<double>();
    r.rpe5_pct = a.contains("rpe_percent_by_distance") && a["rpe_percent_by_distance"].contains("5m")
                     ? a["rpe_percent_by_distance"]["5m"]["median"].get<double>()
                     : -1.0;
    r.incl_deg = a["orientation_deg"]["inclination_rmse"].get<double>();
    r.dist = a["gt_length_m"].get<double>();
    if (s.contains("vio")) {
      r.ms = s["vio"]["ms_per_frame_median"].get<double>();
      r.offset_s = s["vio"]["camera_time_offset_s"].get<double>();
      r.offset_sigma_s = s["vio"]["camera_time_offset_sigma_s"].get<double>();
    }
    r.ok = true;
  } catch (const Error& e) {
    r.error = e.what();
  }
  return r;
}

}  // namespace

int main(int argc, char** argv) {
  int seeds = 20, first = 1;
  double duration = 120.0;
  bool imu_only = true;
  Offsets offsets;
  std::vector<sim::MotionKind> kinds = {sim::MotionKind::kHandheld, sim::MotionKind::kDrone};
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--seeds" && i + 1 < argc) {
      seeds = std::atoi(argv[++i]);
    } else if (a == "--first" && i + 1 < argc) {
      first = std::atoi(argv[++i]);
    } else if (a == "--duration" && i + 1 < argc) {
      duration = std::atof(argv[++i]);
    } else if (a == "--true-offset" && i + 1 < argc) {
      offsets.true_s = std::atof(argv[++i]);
    } else if (a == "--estimate-offset") {
      offsets.estimate = true;
    } else if (a == "--given-offset") {
      offsets.given = true;
    } else if (a == "--no-imu-only") {
      imu_only = false;
    } else if (a == "--kind" && i + 1 < argc) {
      const std::string k = argv[++i];
      if (k != "both") kinds = {sim::parse_motion_kind(k)};
    } else {
      std::fprintf(stderr, "unknown argument '%s'\n", a.c_str());
      return 2;
    }
  }
  const std::string out = "/tmp/nav4d_vio_sim";
  for (auto kind : kinds) {
    std::printf("%s, %d seeds from %d, %.0f s each\n", sim::to_string(kind).c_str(), seeds, first, duration);
    std::printf("camera offset: true %.4f s, %s\n", offsets.true_s,
                offsets.estimate ? "estimated online from 0"
                : offsets.given  ? "given"
                                 : "not given (0)");
    std::printf("%5s %8s %9s %9s %9s %8s %12s %11s %9s\n", "seed", "dist_m", "ate_%", "rpe5m_%", "incl_deg", "ms/fr",
                "imu_ate_%", "offset_ms", "sigma_ms");
    std::vector<double> ate, rpe, incl, ms, imu, off_err;
    int failed = 0, over = 0;
    for (int s = first; s < first + seeds; ++s) {
      const Row v = run_one(kind, static_cast<std::uint64_t>(s), duration, true, out, offsets);
      const Row i = imu_only ? run_one(kind, static_cast<std::uint64_t>(s), duration, false, out, offsets) : Row{};
      if (!v.ok) {
        ++failed;
        std::printf("%5d failed: %s\n", s, v.error.c_str());
        continue;
      }
      ate.push_back(v.ate_pct);
      rpe.push_back(v.rpe5_pct);
      incl.push_back(v.incl_deg);
      ms.push_back(v.ms);
      if (i.ok) imu.push_back(i.ate_pct);
      off_err.push_back(std::abs(v.offset_s - offsets.true_s) * 1e3);
      if (v.ate_pct > 0.5) ++over;
      std::printf("%5d %8.2f %9.3f %9.3f %9.3f %8.1f %12.1f %11.2f %9.2f\n", s, v.dist, v.ate_pct, v.rpe5_pct,
                  v.incl_deg, v.ms, i.ok ? i.ate_pct : -1.0, v.offset_s * 1e3, v.offset_sigma_s * 1e3);
      std::fflush(stdout);
    }
    std::printf(
        "median: ATE %.3f %% (worst %.3f %%, %d over 0.5 %%), RPE 5 m %.3f %% (worst %.3f %%), "
        "inclination %.3f deg, %.1f ms/frame; IMU only ATE %.1f %%; offset error %.2f ms (worst %.2f); %d failed\n\n",
        median(ate), ate.empty() ? 0.0 : *std::max_element(ate.begin(), ate.end()), over, median(rpe),
        rpe.empty() ? 0.0 : *std::max_element(rpe.begin(), rpe.end()), median(incl), median(ms), median(imu),
        median(off_err), off_err.empty() ? 0.0 : *std::max_element(off_err.begin(), off_err.end()), failed);
  }
  return 0;
}
