/// @file
/// @brief `nav4d simulate`: the built-in walk as an ASL recording.
#include <iostream>
#include <memory>

#include "commands.hpp"
#include "nav4d/jobs/jobs.hpp"

namespace nav4d::cli {

void add_simulate(CLI::App& app, Registry& registry) {
  struct Args {
    std::string out;
    std::uint64_t seed = 1;
    double duration = 120.0;
    bool no_mag = false;
    bool force = false;
    std::string motion = "walk";
  };
  auto a = std::make_shared<Args>();
  CLI::App* sub = app.add_subcommand(
      "simulate",
      "write a simulated recording with ground truth (ASL layout): a walk, or a motion with stereo cameras");
  sub->add_option("--out", a->out, "output folder")->required();
  sub->add_option("--seed", a->seed, "random seed (same seed, same recording)")->capture_default_str();
  sub->add_option("--duration", a->duration, "length in seconds")->capture_default_str();
  sub->add_flag("--no-mag", a->no_mag, "no magnetometer stream");
  sub->add_flag("--force", a->force, "write into a folder that is not empty");
  sub->add_option("--motion", a->motion,
                  "walk (IMU, magnetometer), or handheld or drone (never stopping, with a rendered stereo camera at "
                  "20 Hz in mav0/cam0 and mav0/cam1)")
      ->check(CLI::IsMember({"walk", "handheld", "drone"}))
      ->capture_default_str();
  registry.add(sub, [a] {
    jobs::SimulateOptions o;
    o.out_dir = a->out;
    o.walk.seed = a->seed;
    o.walk.duration_s = a->duration;
    o.walk.with_mag = !a->no_mag;
    o.force = a->force;
    o.motion = motion_from(a->motion, a->seed, a->duration);
    std::cout << "wrote " << jobs::simulate(o).string() << "/mav0\n";
    return 0;
  });
}

}  // namespace nav4d::cli
