/// @file
/// @brief libFuzzer harness: an image file as the stereo readers decode it (image::read_png on
/// libpng; stereo::read_disparity: 8/16-bit grey; stereo::read_pair: colour).
#include "fuzz_input.hpp"
#include "nav4d/core/error.hpp"
#include "nav4d/stereo/stereo_io.hpp"

namespace {

void read_png(const std::filesystem::path& file) {
  try {
    (void)nav4d::stereo::read_disparity(file, 256.0);
  } catch (const nav4d::Error&) {
  }
  (void)nav4d::stereo::read_pair(file, file);
}

}  // namespace

NAV4D_FUZZ_TARGET(read_png(nav4d::fuzz::as_file(data, size, "image.png")))
