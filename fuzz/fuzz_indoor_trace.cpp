/// @file
/// @brief libFuzzer harness: an indoor phone trace (io::read_indoor_trace).
#include "fuzz_input.hpp"
#include "nav4d/core/error.hpp"
#include "nav4d/io/indoor_io.hpp"

using nav4d::fuzz::as_file;

NAV4D_FUZZ_TARGET((void)nav4d::io::read_indoor_trace(as_file(data, size, "trace.txt")))
