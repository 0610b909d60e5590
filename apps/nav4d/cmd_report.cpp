/// @file
/// @brief `nav4d report DIR`: re-renders pictures and report.html from a run's outputs.
#include <iostream>
#include <memory>

#include "commands.hpp"
#include "nav4d/jobs/report_job.hpp"

namespace nav4d::cli {

void add_report(CLI::App& app, Registry& registry) {
  auto dir = std::make_shared<std::string>();
  CLI::App* sub = app.add_subcommand("report", "Re-render the pictures and report.html of a run folder without recomputing");
  sub->add_option("dir", *dir, "the --out folder of nav4d run")->required();
  registry.add(sub, [dir] {
    std::cout << "report: " << jobs::report(*dir).string() << '\n';
    return 0;
  });
}

}  // namespace nav4d::cli
