/// @file
/// @brief GPS as the world reference on the comma2k19 drive (docs/gnss.md, docs/benchmarks.md):
/// the u-blox fixes alone against comma's pose (at their log time and with their best constant
/// delay removed), the fused run (nav4d run's defaults), outages started every 2 s after the
/// first 20 s (10 s and 30 s, IMU only and with CAN speed; the distribution over the starts),
/// and the cost of the GNSS updates against the IMU-only pipeline in the same process.
/// Usage: gnss_comma [SEGMENT_OR_DATA_DIR]  (default $NAV4D_DATA_DIR/comma2k19-example).
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "nav4d/core/error.hpp"
#include "nav4d/eval/trajectory_metrics.hpp"
#include "nav4d/geo/geodesy.hpp"
#include "nav4d/jobs/jobs.hpp"

using namespace nav4d;
namespace fs = std::filesystem;

namespace {

jobs::RunOptions base_options(const fs::path& rec) {
  jobs::RunOptions o;
  o.recording = rec;
  o.out_dir = fs::temp_directory_path() / "nav4d_gnss_comma";
  o.settings.c = 299792458.0;
  o.report = false;
  return o;
}

/// The fixes alone: horizontal error against the pose with each fix moved `delay_s` earlier.
std::pair<double, double> fixes_alone(const imu::Recording& rec, double delay_s) {
  const geo::LocalFrame enu(*rec.datum);
  std::vector<double> h;
  std::size_t j = 0;
  for (const auto& f : rec.gnss) {
    const std::int64_t t = f.t_ns - static_cast<std::int64_t>(delay_s * 1e9);
    while (j + 1 < rec.truth.size() && rec.truth[j + 1].t_ns < t) ++j;
    if (j + 1 >= rec.truth.size() || rec.truth[j].t_ns > t) continue;
    const auto& a = rec.truth[j];
    const auto& b = rec.truth[j + 1];
    const double w = static_cast<double>(t - a.t_ns) / static_cast<double>(b.t_ns - a.t_ns);
    const Eigen::Vector3d p = a.p_world + w * (b.p_world - a.p_world);
    h.push_back((enu.enu_from_geodetic(f.position) - p).head<2>().norm());
  }
  return {eval::quantile(h, 0.5), eval::quantile(h, 0.95)};
}

void print_distribution(const char* what, std::vector<double> v) {
  if (v.empty()) return;
  std::printf("  %-34s n=%2zu  median %6.2f  p90 %6.2f  max %6.2f m\n", what, v.size(), eval::quantile(v, 0.5),
              eval::quantile(v, 0.9), *std::max_element(v.begin(), v.end()));
}

}  // namespace

int main(int argc, char** argv) {
  fs::path rec_path;
  if (argc > 1) {
    rec_path = argv[1];
  } else {
    const char* env = std::getenv("NAV4D_DATA_DIR");
    rec_path = fs::path(env && *env ? env : "../shared/data") / "comma2k19-example";
  }
  if (!fs::exists(rec_path)) {
    std::printf("gnss_comma: %s not found (set NAV4D_DATA_DIR or give the segment)\n", rec_path.string().c_str());
    return 0;
  }
  try {
    const imu::Recording rec = io::read_recording(rec_path);
    std::printf("comma2k19: %zu IMU samples, %zu u-blox fixes, %zu CAN speeds, %zu poses\n", rec.imu.size(),
                rec.gnss.size(), rec.speed.size(), rec.truth.size());
    // 1. The fixes alone.
    const auto at_log = fixes_alone(rec, 0.0);
    double best_d = 0.0, best_m = 1e9;
    for (double d = 0.0; d <= 0.4; d += 0.005) {
      const double m = fixes_alone(rec, d).first;
      if (m < best_m) best_m = m, best_d = d;
    }
    const auto at_best = fixes_alone(rec, best_d);
    std::printf("fixes alone, at log time:          horizontal median %.3f m, p95 %.3f m\n", at_log.first,
                at_log.second);
    std::printf("fixes alone, best delay %.3f s:    horizontal median %.3f m, p95 %.3f m\n", best_d, at_best.first,
                at_best.second);
    // 2. The fused run as nav4d run makes it.
    const auto t0 = std::chrono::steady_clock::now();
    const runfolder::RunSummary s = jobs::run(base_options(rec_path)).summary;
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    const auto& g = *s.gnss;
    std::printf(
        "fused (defaults): horizontal median %.3f m, p95 %.3f m, max %.3f m; along %.3f, cross %.3f m; "
        "vertical median %.3f m\n",
        *g.horizontal_median_m, *g.horizontal_p95_m, *g.horizontal_max_m, *g.along_track_median_m,
        *g.cross_track_median_m, *g.vertical_median_m);
    std::printf("  roll %.2f, pitch %.2f, yaw %.2f deg (medians); latency %.4f s (%s); %s\n", *g.roll_median_deg,
                *g.pitch_median_deg, *g.yaw_median_deg, g.latency_s, g.latency_source.c_str(), g.latency_note.c_str());
    std::printf("  %zu of %zu fixes used, %zu gated; speed scale %.4f; run %.0f ms (read, estimate, write)\n", g.used,
                g.fixes, g.rejected_gate, g.speed_scale, ms);
    // 3. Outages, with the latency found on the whole drive (the fixes in an outage are gone).
    const double end_s = s.duration_s + g.start_t_s;
    for (const double dur : {10.0, 30.0}) {
      for (const int mode : {0, 1, 2}) {  // IMU only, IMU + the constraint, IMU + CAN speed + the constraint
        const bool with_speed = mode == 2;
        std::vector<double> at_end, worst;
        for (double start = 20.0; start + dur <= end_s - 1.0; start += 2.0) {
          jobs::RunOptions o = base_options(rec_path);
          o.gnss.latency_s = g.latency_s;
          o.gnss.use_speed = with_speed;
          o.gnss.nhc = mode >= 1;
          o.gnss.outages = {{start, dur}};
          const runfolder::RunSummary so = jobs::run(o).summary;
          if (so.gnss && !so.gnss->outages.empty()) {
            at_end.push_back(so.gnss->outages[0][2]);
            worst.push_back(so.gnss->outages[0][3]);
          }
        }
        std::printf("outage %2.0f s, %s:\n", dur,
                    mode == 0   ? "IMU only"
                    : mode == 1 ? "IMU + non-holonomic constraint"
                                : "with CAN speed");
        print_distribution("horizontal error at the end", at_end);
        print_distribution("largest horizontal error in it", worst);
      }
    }
    // 4. Cost: the IMU-only pipeline against the GNSS-aided one (latency set: one pass).
    imu::PositionerSettings ps;
    ps.c = 299792458.0;
    gnss::GnssSettings gs;
    gs.latency_s = g.latency_s;
    double t_imu = 1e9, t_gnss = 1e9;
    for (int k = 0; k < 5; ++k) {
      auto a = std::chrono::steady_clock::now();
      (void)imu::run_positioning(rec, ps);
      auto b = std::chrono::steady_clock::now();
      (void)gnss::run_gnss_inertial(rec, ps, gs);
      auto c = std::chrono::steady_clock::now();
      t_imu = std::min(t_imu, std::chrono::duration<double>(b - a).count());
      t_gnss = std::min(t_gnss, std::chrono::duration<double>(c - b).count());
    }
    const double n = static_cast<double>(rec.imu.size());
    std::printf(
        "cost: IMU only %.2f M samples/s, with GNSS + CAN %.2f M samples/s (%.0f %% of it; two passes: the "
        "travel axis, then the run)\n",
        n / t_imu * 1e-6, n / t_gnss * 1e-6, 100.0 * t_imu / t_gnss);
  } catch (const Error& e) {
    std::fprintf(stderr, "gnss_comma: %s\n", e.what());
    return 1;
  }
  return 0;
}
