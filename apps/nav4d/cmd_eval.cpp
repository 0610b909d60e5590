/// @file
/// @brief `nav4d eval`: ATE and RPE as evo defines them.
#include <iostream>
#include <memory>

#include "commands.hpp"
#include "nav4d/jobs/jobs.hpp"

namespace nav4d::cli {

void add_eval(CLI::App& app, Registry& registry) {
  struct Args {
    std::string gt;
    std::string est;
    std::string align = "se3";
    double delta = 1.0;
    double max_dt = 0.01;
    std::string json;
  };
  auto a = std::make_shared<Args>();
  CLI::App* sub = app.add_subcommand("eval", "ATE and RPE of an estimate against ground truth (TUM or EuRoC)");
  sub->add_option("gt", a->gt, "ground truth (TUM or EuRoC csv)")->required();
  sub->add_option("est", a->est, "estimate (TUM or EuRoC csv)")->required();
  sub->add_option("--align", a->align, "se3, sim3, posyaw (translation + yaw, 4 DoF) or none")
      ->check(CLI::IsMember({"se3", "sim3", "posyaw", "none"}))
      ->capture_default_str();
  sub->add_option("--delta", a->delta, "RPE interval, s")->capture_default_str();
  sub->add_option("--max-dt", a->max_dt, "largest stamp difference to associate, s")->capture_default_str();
  sub->add_option("--json", a->json, "also write the figures to this JSON file");
  registry.add(sub, [a] {
    jobs::EvalOptions o;
    o.ground_truth = a->gt;
    o.estimate = a->est;
    o.alignment = eval::parse_alignment(a->align);
    o.rpe_delta_s = a->delta;
    o.max_dt_s = a->max_dt;
    if (!a->json.empty()) o.json_out = a->json;
    std::cout << jobs::to_table(jobs::evaluate(o));
    return 0;
  });
}

}  // namespace nav4d::cli
