/// @file
/// @brief libFuzzer harness: a trajectory file: TUM, EuRoC csv or the ORB-SLAM3 camera file (io::read_truth), and
/// trajectory4d.csv.
#include "fuzz_input.hpp"
#include "nav4d/core/error.hpp"
#include "nav4d/io/trajectory_io.hpp"

using nav4d::fuzz::as_file;

NAV4D_FUZZ_TARGET({
  const auto file = as_file(data, size, "trajectory.txt");
  try {
    (void)nav4d::io::read_truth(file);
  } catch (const nav4d::Error&) {
  }
  (void)nav4d::io::read_trajectory4d(file);
})
