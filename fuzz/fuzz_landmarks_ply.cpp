/// @file
/// @brief libFuzzer harness: a run's landmarks.ply as the report reads it (vio::read_landmark_positions).
#include "fuzz_input.hpp"
#include "nav4d/core/error.hpp"
#include "nav4d/vio/landmarks_ply.hpp"

NAV4D_FUZZ_TARGET((void)nav4d::vio::read_landmark_positions(nav4d::fuzz::as_file(data, size, "landmarks.ply")))
