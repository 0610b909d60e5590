/// @file
/// @brief Subcommand registry of the nav4d CLI.
#pragma once

#include <CLI/CLI.hpp>
#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "nav4d/core/enum_names.hpp"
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

/// An option bound directly to an enum of the library through its spelling table: the value's
/// name on the command line, the enum in `target` (whose current value is the default shown).
template <class E, std::size_t N>
CLI::Option* add_enum_option(CLI::App* sub, const std::string& flag, E& target, const EnumNames<E, N>& names,
                             const std::string& help) {
  std::string type;
  for (const auto& e : names) type += (type.empty() ? "" : "|") + std::string(e.name);
  return sub->add_option(flag, target, help)
      ->transform(
          [names](std::string text) -> std::string {
            const auto v = value_of(names, text);
            if (!v) throw CLI::ValidationError("'" + text + "' is not one of " + names_list(names));
            return std::to_string(static_cast<int>(*v));  // what CLI11 converts into the enum
          },
          "", "")
      ->type_name(type)
      ->default_str(std::string(name_of(names, target)));
}

/// The built-in motion a --motion value names: nullopt for "walk" (the walk simulator's), else the
/// never-stopping motion with this seed and duration.
[[nodiscard]] std::optional<sim::MotionSettings> motion_from(const std::string& kind, std::uint64_t seed,
                                                             double duration_s);

/// Adds every working subcommand to `app`.
void register_commands(CLI::App& app, Registry& registry);

}  // namespace nav4d::cli
