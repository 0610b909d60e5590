/// @file
/// @brief libFuzzer harness: a CSV log with units (io::read_recording on a file).
#include "fuzz_input.hpp"
#include "nav4d/core/error.hpp"
#include "nav4d/io/recording_io.hpp"

using nav4d::fuzz::as_file;

NAV4D_FUZZ_TARGET((void)nav4d::io::read_recording(as_file(data, size, "log.csv")))
