/// @file
/// @brief Position accuracy of `nav4d run` on simulated walks over many seeds (causal and
/// smoothed), the figure docs/benchmarks.md reports. Usage:
///   walk_accuracy [--seeds N] [--first S] [--duration S] [key=value ...]
/// keys: zupt_sigma, gravity_after, mag_sigma, threshold, window, hold, cov_block, accel_bias, gyro_bias, jac
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "nav4d/eval/trajectory_metrics.hpp"
#include "nav4d/imu/positioner4d.hpp"
#include "nav4d/io/trajectory_io.hpp"
#include "nav4d/sim/walk_simulator.hpp"

using namespace nav4d;

int main(int argc, char** argv) {
  int seeds = 10;
  int first = 1;
  imu::PositionerSettings ps;
  sim::WalkSettings ws;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--seeds" && i + 1 < argc) {
      seeds = std::atoi(argv[++i]);
      continue;
    }
    if (a == "--first" && i + 1 < argc) {
      first = std::atoi(argv[++i]);
      continue;
    }
    if (a == "--duration" && i + 1 < argc) {
      ws.duration_s = std::atof(argv[++i]);
      continue;
    }
    const auto eq = a.find('=');
    if (eq == std::string::npos) {
      std::fprintf(stderr, "bad argument %s\n", a.c_str());
      return 2;
    }
    const std::string k = a.substr(0, eq);
    const double v = std::atof(a.c_str() + eq + 1);
    if (k == "zupt_sigma")
      ps.ins.zupt_sigma_mps = v;
    else if (k == "gravity_after")
      ps.ins_gravity_after_unaided_s = v;
    else if (k == "mag_sigma")
      ps.ins.mag_heading_sigma_rad = v;
    else if (k == "threshold")
      ps.stationary.threshold = v;
    else if (k == "window")
      ps.stationary.window_s = v;
    else if (k == "hold")
      ps.stationary.hold_in = static_cast<std::size_t>(v);
    else if (k == "cov_block")
      ps.cov_block = static_cast<int>(v);
    else if (k == "accel_bias")
      ws.accel_bias_sigma = v;
    else if (k == "gyro_bias")
      ws.gyro_bias_sigma = v;
    else if (k == "jac")
      ps.ins.mag_full_jacobian = v != 0;
    else if (k == "ba_rw")
      ws.noise.accel_random_walk = v;
    else if (k == "bg_rw")
      ws.noise.gyro_random_walk = v;
    else if (k == "acc_noise")
      ws.noise.accel_noise_density = v;
    else if (k == "gyro_noise")
      ws.noise.gyro_noise_density = v;
    else if (k == "mag_noise")
      ws.noise.mag_noise_ut = v;
    else if (k == "cruise_min")
      ws.cruise_min_mps = v;
    else if (k == "cruise_max")
      ws.cruise_max_mps = v;
    else if (k == "c")
      ps.c = v;
    else if (k == "clamp")
      ps.superluminal = v != 0 ? imu::SuperluminalPolicy::kClamp : imu::SuperluminalPolicy::kError;
    else if (k == "stairs")
      ws.stairs_probability = v;
    else {
      std::fprintf(stderr, "unknown key %s\n", k.c_str());
      return 2;
    }
  }
  std::vector<double> causal;
  std::vector<double> smooth;
  std::printf("%6s %10s %10s %10s %10s %10s %10s\n", "seed", "length_m", "causal_%", "smooth_%", "causal_m",
              "true_vmax", "est_vmax");
  for (int s = first; s < first + seeds; ++s) {
    ws.seed = static_cast<std::uint64_t>(s);
    const imu::Recording rec = sim::simulate_walk(ws);
    StampedTrajectory gt;
    for (const auto& g : rec.truth) gt.push_back({g.t_ns, g.p_world, g.q_world_body});
    const auto a = imu::run_positioning(rec, ps, false);
    const auto b = imu::run_positioning(rec, ps, true);
    const auto ea = eval::evaluate(gt, io::to_stamped(a.poses), eval::Alignment::kSe3, 1.0, 0.001);
    const auto eb = eval::evaluate(gt, io::to_stamped(b.poses), eval::Alignment::kSe3, 1.0, 0.001);
    causal.push_back(ea.ate_percent_of_distance());
    smooth.push_back(eb.ate_percent_of_distance());
    double vt = 0.0;
    double ve = 0.0;
    for (const auto& g : rec.truth) vt = std::max(vt, g.v_world->norm());
    for (const auto& p : a.poses) ve = std::max(ve, p.speed);
    std::printf("%6d %10.2f %10.3f %10.3f %10.3f %10.3f %10.3f\n", s, ea.gt_length_m, causal.back(), smooth.back(),
                ea.ate_m.rmse, vt, ve);
  }
  const auto summary = [](std::vector<double> v, const char* name) {
    std::sort(v.begin(), v.end());
    double m = 0;
    for (double x : v) m += x;
    std::printf("%s: mean %.3f %%  median %.3f %%  worst %.3f %%  (n = %zu)\n", name, m / static_cast<double>(v.size()),
                v[v.size() / 2], v.back(), v.size());
  };
  summary(causal, "causal ATE/distance");
  summary(smooth, "smoothed ATE/distance");
  return 0;
}
