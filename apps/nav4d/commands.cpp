/// @file
/// @brief Subcommand list.
#include "commands.hpp"

namespace nav4d::cli {

void add_run(CLI::App& app, Registry& registry);
void add_simulate(CLI::App& app, Registry& registry);
void add_eval(CLI::App& app, Registry& registry);
void add_stereo(CLI::App& app, Registry& registry);
void add_stereo_eval(CLI::App& app, Registry& registry);
void add_plan(CLI::App& app, Registry& registry);
void add_report(CLI::App& app, Registry& registry);
void add_magmap(CLI::App& app, Registry& registry);

std::optional<sim::MotionSettings> motion_from(const std::string& kind, std::uint64_t seed, double duration_s) {
  if (kind == "walk") return std::nullopt;
  sim::MotionSettings m;
  m.kind = sim::parse_motion_kind(kind);
  m.seed = seed;
  m.duration_s = duration_s;
  return m;
}

void register_commands(CLI::App& app, Registry& registry) {
  add_run(app, registry);
  add_simulate(app, registry);
  add_eval(app, registry);
  add_stereo(app, registry);
  add_stereo_eval(app, registry);
  add_plan(app, registry);
  add_report(app, registry);
  add_magmap(app, registry);
}

}  // namespace nav4d::cli
