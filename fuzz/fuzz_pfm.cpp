/// @file
/// @brief libFuzzer harness: a PFM image (stereo::read_pfm).
#include "fuzz_input.hpp"
#include "nav4d/core/error.hpp"
#include "nav4d/stereo/stereo_io.hpp"

using nav4d::fuzz::as_file;

NAV4D_FUZZ_TARGET((void)nav4d::stereo::read_pfm(as_file(data, size, "image.pfm")))
