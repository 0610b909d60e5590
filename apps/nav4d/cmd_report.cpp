/// @file
/// @brief `nav4d report DIR`: re-renders pictures and report.html from a run's outputs.
#include <iostream>
#include <memory>

#include "commands.hpp"
#include "nav4d/jobs/report_job.hpp"

namespace nav4d::cli {

void add_report(CLI::App& app, Registry& registry) {
  struct Args {
    std::string dir;
    double azimuth = -60.0, elevation = 25.0;
  };
  auto a = std::make_shared<Args>();
  CLI::App* sub =
      app.add_subcommand("report", "Re-render the pictures and report.html of a run folder without recomputing");
  sub->add_option("dir", a->dir, "the --out folder of nav4d run")->required();
  sub->add_option("--azimuth", a->azimuth, "Euclidean view: azimuth, degrees")->capture_default_str();
  sub->add_option("--elevation", a->elevation, "Euclidean view: elevation, degrees")->capture_default_str();
  registry.add(sub, [a] {
    const auto html = jobs::report(a->dir, a->azimuth, a->elevation);
    std::cout << "report: " << html.string() << '\n';
    return 0;
  });
}

}  // namespace nav4d::cli
