/// @file
/// @brief Subcommand registry of the nav4d CLI.
#pragma once

#include <CLI/CLI.hpp>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "nav4d/sim/motion_simulator.hpp"

namespace nav4d::cli {

/// Holds, for each subcommand, the action to run once parsing succeeded.
class Registry {
 public:
  void add(CLI::App* sub, std::function<int()> action) { entries_.push_back({sub, std::move(action)}); }
  /// Runs the action of the subcommand the user chose.
  int run_selected() const {
    for (const auto& e : entries_) {
      if (e.sub->parsed()) return e.action();
    }
    return 0;
  }

 private:
  struct Entry {
    CLI::App* sub;
    std::function<int()> action;
  };
  std::vector<Entry> entries_;
};

/// The built-in motion a --motion value names: nullopt for "walk" (the walk simulator's), else the
/// never-stopping motion with this seed and duration.
[[nodiscard]] std::optional<sim::MotionSettings> motion_from(const std::string& kind, std::uint64_t seed,
                                                             double duration_s);

/// Adds every working subcommand to `app`.
void register_commands(CLI::App& app, Registry& registry);

}  // namespace nav4d::cli
