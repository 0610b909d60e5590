/// @file
/// @brief Trajectory errors as a fixed-width text table (`nav4d eval`).
#include <iomanip>
#include <sstream>

#include "nav4d/eval/trajectory_metrics.hpp"

namespace nav4d::eval {

std::string to_table(const TrajectoryErrors& e) {
  std::ostringstream os;
  os << std::fixed << std::setprecision(4);
  os << "alignment " << to_string(e.alignment) << ", " << e.matched << " matched poses, "
     << "ground-truth length " << e.gt_length_m << " m";
  if (e.alignment == Alignment::kSim3) os << ", scale " << e.transform.s;
  os << "\n";
  os << std::left << std::setw(22) << "metric" << std::right << std::setw(10) << "rmse" << std::setw(10) << "mean"
     << std::setw(10) << "median" << std::setw(10) << "max"
     << "\n";
  const auto row = [&](const char* name, const ErrorStats& s) {
    os << std::left << std::setw(22) << name << std::right << std::setw(10) << s.rmse << std::setw(10) << s.mean
       << std::setw(10) << s.median << std::setw(10) << s.max << "\n";
  };
  row("ATE trans [m]", e.ate_m);
  row("ATE rot [deg]", e.ate_rot_deg);
  std::ostringstream rp;
  rp << "RPE trans/" << e.rpe_delta_s << "s [m]";
  row(rp.str().c_str(), e.rpe_trans_m);
  row("RPE rot [deg]", e.rpe_rot_deg);
  os << "ATE rmse / distance: " << std::setprecision(3) << e.ate_percent_of_distance() << " %\n";
  return os.str();
}

}  // namespace nav4d::eval
