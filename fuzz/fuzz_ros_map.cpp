/// @file
/// @brief libFuzzer harness: a ROS map_server map: the first byte chooses whether the YAML or the PGM is fuzzed, the
/// other is a valid 4x3 map (planning::read_ros_map).
#include <string>

#include "fuzz_input.hpp"
#include "nav4d/core/error.hpp"
#include "nav4d/planning/scenario.hpp"

using nav4d::fuzz::as_file;

namespace {
constexpr char kYaml[] =
    "image: map.pgm\nresolution: 0.5\norigin: [0.0, 0.0, 0.0]\noccupied_thresh: 0.65\nfree_thresh: 0.196\nnegate: 0\n";
constexpr char kPgm[] = "P2\n4 3\n255\n255 255 0 255\n255 0 255 255\n255 255 255 255\n";
}  // namespace

NAV4D_FUZZ_TARGET({
  if (size == 0) return 0;
  const bool fuzz_yaml = (data[0] & 1) != 0;
  const auto rest = data + 1;
  const std::size_t n = size - 1;
  const auto yaml = fuzz_yaml ? as_file(rest, n, "map/map.yaml")
                              : as_file(reinterpret_cast<const std::uint8_t*>(kYaml), sizeof kYaml - 1, "map/map.yaml");
  (void)(fuzz_yaml ? as_file(reinterpret_cast<const std::uint8_t*>(kPgm), sizeof kPgm - 1, "map/map.pgm")
                   : as_file(rest, n, "map/map.pgm"));
  (void)nav4d::planning::read_ros_map(yaml);
})
