/// @file
/// @brief Subcommand list.
#include "commands.hpp"

namespace nav4d::cli {
void register_commands(CLI::App& /*app*/, Registry& /*registry*/) {}
}  // namespace nav4d::cli
