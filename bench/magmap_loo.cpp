/// @file
/// @brief The magnetic reference map, leave one out (docs/indoor.md, docs/benchmarks.md): each
/// walk of a floor localised on the map of the other walks from its first waypoint, beside PDR
/// alone with the same calibration; per walk and in total, and the cost.
/// Usage: magmap_loo [FLOOR_DIR] [--min-duration S] [--max-duration S] [--set KEY=VALUE]...
///   (default $NAV4D_DATA_DIR/indoor-magnetic-site1-f2/data/site1/F2, walks of 50 s or more;
///    KEY a LocaliseSettings field: particles, seed, field_sigma_ut, field_offset_sigma_ut,
///    field_weight, field_nu, heading_walk_deg, start_heading_sigma_deg, step_noise_m,
///    length_sigma, off_floor_weight, smooth; or pdr_between_waypoints, cell_m of the map)
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "nav4d/core/error.hpp"
#include "nav4d/core/parse.hpp"
#include "nav4d/indoor/evaluation.hpp"

using namespace nav4d;
namespace fs = std::filesystem;

int main(int argc, char** argv) {
  try {
    const char* env = std::getenv("NAV4D_DATA_DIR");
    fs::path floor_dir = fs::path(env != nullptr ? env : "../shared/data") / "indoor-magnetic-site1-f2/data/site1/F2";
    indoor::LeaveOneOutSettings s;
    auto& ls = s.localise;
    for (int i = 1; i < argc; ++i) {
      const std::string a = argv[i];
      const auto number = [&](const std::string& what, const std::string& text) {
        const auto v = parse_double(text);
        if (!v) throw InvalidArgument(what + ": '" + text + "' is not a number");
        return *v;
      };
      const auto next = [&]() -> std::string {
        if (i + 1 >= argc) throw InvalidArgument(a + " needs a value");
        return argv[++i];
      };
      if (a == "--min-duration") {
        s.min_duration_s = number(a, next());
      } else if (a == "--max-duration") {
        s.max_duration_s = number(a, next());
      } else if (a == "--set") {
        const std::string kv = next();
        const auto eq = kv.find('=');
        if (eq == std::string::npos) throw InvalidArgument("--set: '" + kv + "' is not KEY=NUMBER");
        const std::string key = kv.substr(0, eq);
        const double v = number("--set " + key, kv.substr(eq + 1));
        if (key == "particles")
          ls.particles = static_cast<int>(v);
        else if (key == "seed")
          ls.seed = static_cast<std::uint64_t>(v);
        else if (key == "field_sigma_ut")
          ls.field_sigma_ut = v;
        else if (key == "field_offset_sigma_ut")
          ls.field_offset_sigma_ut = v;
        else if (key == "field_weight")
          ls.field_weight = v;
        else if (key == "field_nu")
          ls.field_nu = v;
        else if (key == "heading_walk_deg")
          ls.heading_walk_deg = v;
        else if (key == "start_heading_sigma_deg")
          ls.start_heading_sigma_deg = v;
        else if (key == "step_noise_m")
          ls.step_noise_m = v;
        else if (key == "length_sigma")
          ls.length_sigma = v;
        else if (key == "off_floor_weight")
          ls.off_floor_weight = v;
        else if (key == "smooth")
          ls.smooth = v != 0;
        else if (key == "pdr_between_waypoints")
          s.map.pdr_between_waypoints = v != 0;
        else if (key == "cell_m")
          s.map.cell_m = v;
        else
          throw InvalidArgument("--set: unknown key '" + key + "'");
      } else if (!a.empty() && a[0] != '-') {
        floor_dir = a;
      } else {
        throw InvalidArgument("unknown option '" + a + "'");
      }
    }
    if (!fs::is_directory(floor_dir / "path_data_files")) {
      std::printf("SKIP: no floor with path_data_files/ at %s (set NAV4D_DATA_DIR)\n", floor_dir.string().c_str());
      return 0;
    }
    const indoor::LeaveOneOut r = indoor::leave_one_out(floor_dir, s);
    std::printf("floor %s: %zu walks read and prepared in %.0f ms; the map of all walks in %.0f ms\n", r.floor.c_str(),
                r.walks_read, r.prepare_ms, r.map_ms);
    std::fputs(indoor::to_table(r).c_str(), stdout);
    std::printf("cost: %.1f ms per 100 s of walk with %d particles (one thread)\n", r.localise_ms_per_100s,
                ls.particles);
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "magmap_loo: %s\n", e.what());
    return 1;
  }
}
