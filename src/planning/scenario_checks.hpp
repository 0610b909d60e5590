/// @file
/// @brief The checks a scenario's parts share between Scenario::validate() and the file readers.
/// Private to the planning module.
#pragma once
#include <string>
#include <utility>

#include "nav4d/core/error.hpp"
#include "nav4d/planning/scenario.hpp"

namespace nav4d::planning::detail {

/// What an obstacle must be on its own; errors (InvalidArgument) name `file` and the obstacle's
/// field `f` there.
void check_obstacle(const MovingObstacle& o, const std::string& file, const std::string& f);

/// Runs a check of values read from a file: its InvalidArgument becomes a DataError (the value
/// came from a file, not from a caller); SuperluminalError (v >= c) stays its own kind.
template <typename Check>
void as_data(Check&& check) {
  try {
    std::forward<Check>(check)();
  } catch (const SuperluminalError&) {
    throw;
  } catch (const InvalidArgument& e) {
    throw DataError(e.what());
  }
}

}  // namespace nav4d::planning::detail
