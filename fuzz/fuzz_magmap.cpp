/// @file
/// @brief libFuzzer harness: a magnetic map file (indoor::MagneticMap::load).
#include "fuzz_input.hpp"
#include "nav4d/core/error.hpp"
#include "nav4d/indoor/magnetic_map.hpp"

using nav4d::fuzz::as_file;

NAV4D_FUZZ_TARGET((void)nav4d::indoor::MagneticMap::load(as_file(data, size, "map.json")))
