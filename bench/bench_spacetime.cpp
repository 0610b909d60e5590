/// @file
/// @brief Per-call cost of Gamma, the boost and the 10-DoF pose (Google Benchmark). The naive
/// Gamma 1/sqrt(1 - v^2/c^2) runs beside the stable form as the in-process baseline.
#include <benchmark/benchmark.h>

#include <cmath>

#include "nav4d/spacetime/lorentz.hpp"
#include "nav4d/spacetime/spacetime_pose.hpp"

using namespace nav4d::spacetime;

static void BM_GammaNaiveBaseline(benchmark::State& state) {
  double v = 0.3;
  for (auto _ : state) {
    benchmark::DoNotOptimize(v);
    benchmark::DoNotOptimize(1.0 / std::sqrt(1.0 - (v * v) / (1.0 * 1.0)));
  }
}
BENCHMARK(BM_GammaNaiveBaseline);

static void BM_Gamma(benchmark::State& state) {
  double v = 0.3;
  for (auto _ : state) {
    benchmark::DoNotOptimize(v);
    benchmark::DoNotOptimize(lorentz_factor(v, 1.0));
  }
}
BENCHMARK(BM_Gamma);

static void BM_Boost(benchmark::State& state) {
  Eigen::Vector3d v(0.2, -0.3, 0.1);
  for (auto _ : state) {
    benchmark::DoNotOptimize(v);
    benchmark::DoNotOptimize(boost(v, 1.0));
  }
}
BENCHMARK(BM_Boost);

static void BM_PoseFromAngles(benchmark::State& state) {
  const FourVector t(1, 2, 3, 4);
  const Angles6 a{0.1, 0.2, 0.3, 0.4, 0.5, 0.6};
  for (auto _ : state) benchmark::DoNotOptimize(SpacetimePose(t, a));
}
BENCHMARK(BM_PoseFromAngles);

static void BM_PoseCompose(benchmark::State& state) {
  const SpacetimePose a(FourVector(1, 2, 3, 4), Angles6{0.1, 0.2, 0.3, 0.4, 0.5, 0.6});
  const SpacetimePose b(FourVector(-1, 0, 1, 2), Angles6{-0.3, 0.1, 0.2, 0.0, 0.1, -0.2});
  for (auto _ : state) benchmark::DoNotOptimize(a * b);
}
BENCHMARK(BM_PoseCompose);

static void BM_PoseAct(benchmark::State& state) {
  const SpacetimePose a(FourVector(1, 2, 3, 4), Angles6{0.1, 0.2, 0.3, 0.4, 0.5, 0.6});
  FourVector chi(1, 1, 1, 1);
  for (auto _ : state) {
    benchmark::DoNotOptimize(chi);
    benchmark::DoNotOptimize(a.act(chi));
  }
}
BENCHMARK(BM_PoseAct);

BENCHMARK_MAIN();
