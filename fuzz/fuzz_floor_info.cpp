/// @file
/// @brief libFuzzer harness: a floor folder's floor_info.json (io::read_floor_info).
#include "fuzz_input.hpp"
#include "nav4d/core/error.hpp"
#include "nav4d/io/indoor_io.hpp"

using nav4d::fuzz::as_file;

NAV4D_FUZZ_TARGET((void)nav4d::io::read_floor_info(as_file(data, size, "floor/floor_info.json").parent_path()))
