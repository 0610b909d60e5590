/// @file
/// @brief libFuzzer harness: a Kalibr/ASL camera sensor.yaml (io::read_camera_yaml).
#include "fuzz_input.hpp"
#include "nav4d/core/error.hpp"
#include "nav4d/io/camera_io.hpp"

using nav4d::fuzz::as_file;

NAV4D_FUZZ_TARGET((void)nav4d::io::read_camera_yaml(as_file(data, size, "sensor.yaml")))
