/// @file
/// @brief libFuzzer harness: a GNSS log, CSV or NMEA 0183 by content (io::read_gnss).
#include "fuzz_input.hpp"
#include "nav4d/core/error.hpp"
#include "nav4d/io/gnss_io.hpp"

using nav4d::fuzz::as_file;

NAV4D_FUZZ_TARGET((void)nav4d::io::read_gnss(as_file(data, size, "fixes.log")))
