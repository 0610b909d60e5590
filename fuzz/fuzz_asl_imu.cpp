/// @file
/// @brief libFuzzer harness: an ASL/EuRoC folder's imu0/data.csv (io::read_asl).
#include "fuzz_input.hpp"
#include "nav4d/core/error.hpp"
#include "nav4d/io/recording_io.hpp"

using nav4d::fuzz::as_file;

NAV4D_FUZZ_TARGET({
  const auto file = as_file(data, size, "asl/mav0/imu0/data.csv");
  (void)nav4d::io::read_asl(file.parent_path().parent_path().parent_path());
})
