/// @file
/// @brief libFuzzer harness: a scenario JSON document (planning::parse_scenario) and an obstacles file
/// (planning::read_obstacles).
#include "fuzz_input.hpp"
#include "nav4d/core/error.hpp"
#include "nav4d/planning/scenario.hpp"

using nav4d::fuzz::as_file;

NAV4D_FUZZ_TARGET({
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    (void)nav4d::planning::parse_scenario(text, "fuzz input", nav4d::fuzz::work_dir());
  } catch (const nav4d::Error&) {
  }
  (void)nav4d::planning::read_obstacles(as_file(data, size, "obstacles.json"));
})
