/// @file
/// @brief Whole 4D positioning pipeline in one thread, samples per second, against a plain
/// strapdown integration (quaternion + gravity removal + Euler steps, no filter) run in the same
/// process on the same simulated recording. Prints both rates (best of REPS runs) and their ratio.
/// Usage: bench_pipeline [DURATION_S=600] [REPS=25]
#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <optional>

#include "nav4d/core/parse.hpp"
#include "nav4d/imu/ins_filter.hpp"
#include "nav4d/imu/positioner4d.hpp"
#include "nav4d/sim/walk_simulator.hpp"
#include "nav4d/spacetime/so3.hpp"

using namespace nav4d;
using Clock = std::chrono::steady_clock;

namespace {

double plain_strapdown(const imu::Recording& rec, Eigen::Vector3d& p_out) {
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
  Eigen::Vector3d v = Eigen::Vector3d::Zero();
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  const Eigen::Vector3d g(0, 0, -9.80665);
  const auto t0 = Clock::now();
  for (std::size_t i = 1; i < rec.imu.size(); ++i) {
    const double dt = static_cast<double>(rec.imu[i].t_ns - rec.imu[i - 1].t_ns) * 1e-9;
    q = (q * spacetime::exp_so3(rec.imu[i].gyro_radps * dt)).normalized();
    const Eigen::Vector3d a = q * rec.imu[i].accel_mps2 + g;
    p += v * dt + 0.5 * a * dt * dt;
    v += a * dt;
  }
  p_out = p;
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

}  // namespace

int main(int argc, char** argv) {
  const std::optional<double> d = argc > 1 ? parse_double(argv[1]) : 600.0;
  const std::optional<std::int64_t> r = argc > 2 ? parse_int64(argv[2]) : std::int64_t{25};
  if (argc > 3 || !d || !(*d > 0.0) || !r || *r < 1) {
    std::fprintf(stderr, "usage: bench_pipeline [DURATION_S > 0 (default 600)] [REPETITIONS >= 1 (default 25)]\n");
    return 2;
  }
  const double duration = *d;
  const int reps = static_cast<int>(std::min<std::int64_t>(*r, 1'000'000));
  sim::WalkSettings w;
  w.duration_s = duration;
  const imu::Recording rec = sim::simulate_walk(w);
  const double n = static_cast<double>(rec.imu.size());
  double best_pipe = 1e9;
  double best_plain = 1e9;
  std::size_t poses = 0;
  Eigen::Vector3d sink;
  for (int rep = 0; rep < reps; ++rep) {
    best_plain = std::min(best_plain, plain_strapdown(rec, sink));
    const auto t0 = Clock::now();
    const auto traj = imu::run_positioning(rec, imu::PositionerSettings{});
    best_pipe = std::min(best_pipe, std::chrono::duration<double>(Clock::now() - t0).count());
    poses = traj.poses.size();
  }
  std::printf("recording: %.0f s at 200 Hz, %zu samples (%zu poses)\n", duration, rec.imu.size(), poses);
  std::printf("nav4d 4D pipeline (ESKF + ZUPT + mag + 4D quantities): %.2f million samples/s\n", n / best_pipe / 1e6);
  std::printf("plain strapdown integration baseline:                 %.2f million samples/s\n", n / best_plain / 1e6);
  std::printf("ratio pipeline / baseline: %.3f  (end position of baseline %.1f m from start)\n", best_plain / best_pipe,
              sink.norm());
  return 0;
}
