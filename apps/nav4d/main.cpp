/// @file
/// @brief The nav4d command-line tool: a thin shell over the library. Each subcommand parses its
/// options and makes one library call; errors become one stderr line and an exit code
/// (0 ok, 1 runtime or data error, 2 usage error, 3 no result).
#include <CLI/CLI.hpp>
#include <exception>
#include <iostream>

#include "commands.hpp"
#include "nav4d/core/error.hpp"
#include "nav4d/core/memory.hpp"
#include "nav4d/core/version.hpp"

int main(int argc, char** argv) {
  nav4d::keep_freed_memory();  // frames of images are allocated and freed over and over
  CLI::App app{"nav4d: 4D (space-time) robot navigation from IMU and stereo recordings"};
  app.set_version_flag("--version", std::string("nav4d ") + nav4d::version());
  app.require_subcommand(0, 1);
  nav4d::cli::Registry registry;
  nav4d::cli::register_commands(app, registry);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  if (app.get_subcommands().empty()) {
    std::cout << app.help();
    return 0;
  }
  try {
    return registry.run_selected();
  } catch (const nav4d::SuperluminalError& e) {
    std::cerr << "nav4d: error: " << e.what() << '\n';
    return 1;
  } catch (const nav4d::NoResult& e) {
    std::cerr << "nav4d: no result: " << e.what() << '\n';
    return 3;
  } catch (const nav4d::InvalidArgument& e) {
    std::cerr << "nav4d: invalid argument: " << e.what() << '\n';
    return 2;
  } catch (const nav4d::Error& e) {
    std::cerr << "nav4d: error: " << e.what() << '\n';
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "nav4d: internal error: " << e.what() << '\n';
    return 1;
  }
}
