/// @file
/// @brief `nav4d magmap build WALK... --floor DIR --out MAP`: the magnetic reference map of a floor.
#include <iostream>
#include <memory>
#include <vector>

#include "commands.hpp"
#include "nav4d/indoor/evaluation.hpp"

namespace nav4d::cli {

void add_magmap(CLI::App& app, Registry& registry) {
  struct Args {
    std::vector<std::string> walks;
    std::string floor, out = "magmap.json";
  };
  auto a = std::make_shared<Args>();
  auto map = std::make_shared<indoor::MapSettings>();
  CLI::App* group = app.add_subcommand("magmap", "Magnetic reference maps of indoor floors (docs/indoor.md)");
  group->require_subcommand(1);
  CLI::App* sub = group->add_subcommand(
      "build", "Build a floor's magnetic map from phone walks with waypoints: MAP (JSON) and MAP's .png picture");
  sub->add_option("walks", a->walks, "trace files, or folders of them (a floor folder's path_data_files/)")->required();
  sub->add_option("--floor", a->floor, "the floor folder (floor_info.json, floor_image.png)")->required();
  sub->add_option("--out", a->out, "the map file (JSON)")->capture_default_str();
  sub->add_option("--cell", map->cell_m, "grid cell, m")->capture_default_str();
  registry.add(sub, [a, map] {
    std::vector<std::filesystem::path> walks(a->walks.begin(), a->walks.end());
    const indoor::MagmapBuildResult r = indoor::build_magmap(walks, a->floor, a->out, {}, *map);
    std::size_t with_data = 0;
    for (const float w : r.map.weight) with_data += w >= static_cast<float>(r.map.min_weight) ? 1 : 0;
    std::cout << "magnetic map of floor " << (r.map.floor_id.empty() ? "(no id)" : r.map.floor_id) << ": "
              << r.map.walks << " of " << r.walks_read << " walks (" << r.walks_without_waypoints
              << " without two waypoints), " << r.map.samples << " samples, " << with_data << " cells of "
              << r.map.cell_m << " m with data; step k " << r.map.weinberg_k << ", heading offset "
              << r.map.heading_offset_rad * 180.0 / 3.141592653589793 << " deg; " << r.build_ms << " ms\n"
              << "wrote " << r.file.string() << "\n"
              << "wrote " << r.picture.string() << "\n";
    return 0;
  });

  auto eval = std::make_shared<indoor::LeaveOneOutSettings>();
  auto floor = std::make_shared<std::string>();
  CLI::App* ev = group->add_subcommand(
      "evaluate", "Leave one out over a floor's walks: each localised on the map of the others, beside PDR alone");
  ev->add_option("floor", *floor, "the floor folder (floor_info.json, floor_image.png, path_data_files/)")->required();
  ev->add_option("--min-duration", eval->min_duration_s, "score walks of at least this many seconds")
      ->capture_default_str();
  ev->add_option("--particles", eval->localise.particles, "particles")->capture_default_str();
  ev->add_flag("--smooth", eval->localise.smooth,
               "score the smoothed track (the whole walk) instead of the causal one");
  registry.add(ev, [eval, floor] {
    const indoor::LeaveOneOut r = indoor::leave_one_out(*floor, *eval);
    std::cout << indoor::to_table(r);
    return r.rows.empty() ? 3 : 0;
  });
}

}  // namespace nav4d::cli
