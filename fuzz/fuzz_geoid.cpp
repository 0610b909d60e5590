/// @file
/// @brief libFuzzer harness: a GTX geoid grid (geo::GeoidGrid::read_gtx) and a query of it.
#include "fuzz_input.hpp"
#include "nav4d/core/error.hpp"
#include "nav4d/geo/geoid.hpp"

namespace {

void read_and_query(const std::filesystem::path& file) {
  const auto g = nav4d::geo::GeoidGrid::read_gtx(file);
  try {
    (void)g.undulation_m(12.5, -33.25);
  } catch (const nav4d::InvalidArgument&) {  // outside the grid, or no value there
  }
}

}  // namespace

NAV4D_FUZZ_TARGET(read_and_query(nav4d::fuzz::as_file(data, size, "grid.gtx")))
