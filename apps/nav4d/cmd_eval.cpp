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
    std::string json;
  };
  auto a = std::make_shared<Args>();
  auto opt = std::make_shared<jobs::EvalOptions>();  // bound directly: one default for each
  CLI::App* sub = app.add_subcommand("eval", "ATE and RPE of an estimate against ground truth (TUM or EuRoC)");
  sub->add_option("gt", a->gt, "ground truth (TUM or EuRoC csv)")->required();
  sub->add_option("est", a->est, "estimate (TUM or EuRoC csv)")->required();
  add_enum_option(sub, "--align", opt->alignment, eval::kAlignmentNames,
                  "the alignment (posyaw: translation + yaw, 4 DoF)");
  sub->add_option("--delta", opt->rpe_delta_s, "RPE interval, s")->capture_default_str();
  sub->add_option("--max-dt", opt->max_dt_s, "largest stamp difference to associate, s")->capture_default_str();
  sub->add_option("--json", a->json, "also write the figures to this JSON file");
  registry.add(sub, [a, opt] {
    jobs::EvalOptions o = *opt;
    o.ground_truth = a->gt;
    o.estimate = a->est;
    if (!a->json.empty()) o.json_out = a->json;
    std::cout << eval::to_table(jobs::evaluate(o));
    return 0;
  });
}

}  // namespace nav4d::cli
