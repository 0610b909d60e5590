# Accuracy and speed programs (docs/benchmarks.md); built in CI, never gating pass/fail.
nav4d_executable(walk_accuracy SOURCES walk_accuracy.cpp DEPS nav4d::io nav4d::sim nav4d::eval)
nav4d_executable(bench_spacetime SOURCES bench_spacetime.cpp DEPS nav4d::spacetime benchmark::benchmark)
nav4d_executable(bench_pipeline SOURCES bench_pipeline.cpp DEPS nav4d::imu nav4d::sim)
nav4d_executable(stereo_middlebury SOURCES stereo_middlebury.cpp DEPS nav4d::stereo)
nav4d_executable(plan_random SOURCES plan_random.cpp DEPS nav4d::planning)
nav4d_executable(perception_mh01 SOURCES perception_mh01.cpp DEPS nav4d::perception nav4d::vio)
nav4d_executable(vio_sim SOURCES vio_sim.cpp DEPS nav4d::jobs)
nav4d_executable(broad_all SOURCES broad_all.cpp DEPS nav4d::jobs)
