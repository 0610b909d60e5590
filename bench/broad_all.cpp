/// @file
/// @brief Orientation on every BROAD trial found: nav4d's total, heading and inclination RMSE
/// (the published protocol, nav4d's own summary figures) in AHRS and INS mode with the one
/// default setting, beside VQF 9D online and offline (default parameters, as issue 23 measured
/// them on the 14 shared trials). Usage: broad_all [DATA_DIR] [--set name=value ...]  (default $NAV4D_DATA_DIR or
/// ../shared/data; trials under broad/data_hdf5/).
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "nav4d/core/error.hpp"
#include "nav4d/jobs/jobs.hpp"

using namespace nav4d;
namespace fs = std::filesystem;

namespace {

/// VQF 9D total RMSE in degrees (online, offline), from issue 23's table.
const std::map<std::string, std::pair<double, double>> kVqf = {
    {"02", {1.38, 1.01}}, {"05", {0.99, 0.63}}, {"09", {1.49, 1.52}}, {"10", {1.80, 2.09}}, {"11", {0.90, 0.61}},
    {"14", {0.73, 0.36}}, {"18", {0.81, 0.68}}, {"24", {1.55, 1.16}}, {"27", {6.73, 6.41}}, {"30", {2.57, 4.30}},
    {"32", {7.67, 1.71}}, {"33", {3.75, 1.81}}, {"35", {1.09, 1.41}}, {"36", {2.39, 3.26}}};

struct Score {
  bool ok = false;
  double total = 0, heading = 0, inclination = 0, top_speed = 0;
  std::string error;
};

/// Settings to try (--set name=value), applied on top of the defaults in both modes.
imu::PositionerSettings g_base;

Score score(const fs::path& trial, imu::EstimatorMode mode, const fs::path& out) {
  jobs::RunOptions o;
  o.settings = g_base;
  o.recording = trial;
  o.out_dir = out;
  o.settings.c = 299792458.0;
  o.settings.mode = mode;
  o.settings.superluminal = imu::SuperluminalPolicy::kClamp;
  o.report = false;
  o.perception = false;
  Score s;
  try {
    const runfolder::RunSummary r = jobs::run(o).summary;
    if (!r.accuracy || !r.accuracy->orientation) {
      s.error = r.accuracy && r.accuracy->orientation_error ? *r.accuracy->orientation_error : "not scored";
      return s;
    }
    s.total = r.accuracy->orientation->total_deg.rmse;
    s.heading = r.accuracy->orientation->heading_deg.rmse;
    s.inclination = r.accuracy->orientation->inclination_deg.rmse;
    s.top_speed = r.top_speed_mps;
    s.ok = true;
  } catch (const Error& e) {
    s.error = e.what();
  }
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  const char* env = std::getenv("NAV4D_DATA_DIR");
  fs::path data = env ? fs::path(env) : fs::path("../shared/data");
  for (int k = 1; k < argc; ++k) {
    const std::string a = argv[k];
    if (a == "--set" && k + 1 < argc) {
      const std::string kv = argv[++k];
      const auto eq = kv.find('=');
      const std::string key = kv.substr(0, eq);
      const double v = eq == std::string::npos ? 1.0 : std::atof(kv.c_str() + eq + 1);
      if (key == "ins_gravity_after_unaided_s")
        g_base.ins_gravity_after_unaided_s = v;
      else if (key == "gravity_tau_s")
        g_base.gravity_tau_s = v;
      else if (key == "gravity_sigma_mps2")
        g_base.gravity_sigma_mps2 = v;
      else if (key == "accel_reject_mps2")
        g_base.accel_reject_mps2 = v;
      else if (key == "use_mag")
        g_base.use_mag = v != 0;
      else if (key == "mag_norm_tol")
        g_base.ins.mag_norm_tol = v;
      else if (key == "mag_dip_tol_rad")
        g_base.ins.mag_dip_tol_rad = v;
      else if (key == "mag_gate_chi2")
        g_base.ins.mag_gate_chi2 = v;
      else if (key == "mag_heading_sigma_rad")
        g_base.ins.mag_heading_sigma_rad = v;
      else {
        std::fprintf(stderr, "unknown setting '%s'\n", key.c_str());
        return 2;
      }
    } else {
      data = a;
    }
  }
  const fs::path dir = data / "broad" / "data_hdf5";
  if (!fs::is_directory(dir)) {
    std::printf("skipped: no BROAD trials in %s\n", dir.string().c_str());
    return 0;
  }
  std::vector<fs::path> trials;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.path().extension() == ".hdf5") trials.push_back(e.path());
  }
  std::sort(trials.begin(), trials.end());
  const fs::path out = fs::temp_directory_path() / "nav4d-broad-all";
  std::printf("%-44s %7s %7s | %7s %7s %7s | %7s %7s %7s %8s\n", "trial (total RMSE, deg)", "VQF on", "VQF off", "ahrs",
              "head", "incl", "ins", "head", "incl", "v_max");
  double sum_ahrs = 0, sum_ins = 0, sum_on = 0, sum_off = 0;
  int n = 0, n_vqf = 0, ahrs_le_vqf = 0, ins_le_vqf = 0;
  for (const auto& t : trials) {
    const Score a = score(t, imu::EstimatorMode::kAhrs, out / "ahrs");
    const Score i = score(t, imu::EstimatorMode::kIns, out / "ins");
    const std::string id = t.filename().string().substr(0, 2);
    const auto vqf = kVqf.find(id);
    char von[16] = "-", voff[16] = "-";
    if (vqf != kVqf.end()) {
      std::snprintf(von, sizeof von, "%.2f", vqf->second.first);
      std::snprintf(voff, sizeof voff, "%.2f", vqf->second.second);
    }
    std::printf("%-44s %7s %7s | %7.2f %7.2f %7.2f | %7.2f %7.2f %7.2f %8.2f\n", t.stem().string().c_str(), von, voff,
                a.total, a.heading, a.inclination, i.total, i.heading, i.inclination, i.top_speed);
    if (!a.ok) std::printf("  ahrs: %s\n", a.error.c_str());
    if (!i.ok) std::printf("  ins: %s\n", i.error.c_str());
    if (a.ok && i.ok) {
      sum_ahrs += a.total;
      sum_ins += i.total;
      ++n;
      if (vqf != kVqf.end()) {
        sum_on += vqf->second.first;
        sum_off += vqf->second.second;
        ++n_vqf;
        ahrs_le_vqf += a.total <= vqf->second.first;
        ins_le_vqf += i.total <= vqf->second.first;
      }
    }
  }
  if (n > 0) {
    std::printf("%-44s %7.2f %7.2f | %7.2f %15s | %7.2f\n", "mean", n_vqf ? sum_on / n_vqf : 0.0,
                n_vqf ? sum_off / n_vqf : 0.0, sum_ahrs / n, "", sum_ins / n);
    std::printf("trials at or below VQF online: ahrs %d of %d, ins %d of %d\n", ahrs_le_vqf, n_vqf, ins_le_vqf, n_vqf);
  }
  fs::remove_all(out);
  return 0;
}
