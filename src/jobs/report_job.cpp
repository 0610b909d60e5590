/// @file
/// @brief `nav4d report`.
#include "nav4d/jobs/report_job.hpp"

#include <cmath>

#include "nav4d/core/error.hpp"
#include "nav4d/core/format.hpp"
#include "nav4d/core/json_file.hpp"
#include "nav4d/imu/trajectory_digest.hpp"
#include "nav4d/io/trajectory_io.hpp"
#include "nav4d/runfolder/layout.hpp"
#include "nav4d/runfolder/report_contents.hpp"
#include "nav4d/viz/canvas.hpp"
#include "nav4d/viz/report.hpp"

namespace nav4d::jobs {
namespace fs = std::filesystem;
namespace run_files = runfolder::run_files;
using runfolder::is_run_folder;
using runfolder::RunSummary;

fs::path report(const fs::path& dir, double azimuth_deg, double elevation_deg) {
  (void)viz::pdf_creation_date();  // a malformed SOURCE_DATE_EPOCH stops before anything is drawn
  const fs::path traj = dir / run_files::kTrajectory4d;
  if (!is_run_folder(dir))
    throw IoError("'" + dir.string() + "' holds no trajectory4d.csv: is it the --out folder of nav4d run?");
  // A long run's file is read pose by pose into the same decimated copy the run draws from.
  imu::TrajectoryDecimator copy;
  io::read_trajectory4d(traj, [&](const imu::Pose4D& p) { copy.add(p); });
  const std::vector<imu::Pose4D> poses = copy.poses();
  if (poses.size() < 2) throw InvalidArgument(traj.string() + " has fewer than 2 poses: nothing to draw");
  const fs::path summary_file = dir / run_files::kSummary;
  const RunSummary summary = fs::exists(summary_file)
                                 ? runfolder::run_summary_from_json(read_json(summary_file), summary_file.string())
                                 : RunSummary{};
  return report(dir, poses, summary, azimuth_deg, elevation_deg);
}

fs::path report(const fs::path& dir, const std::vector<imu::Pose4D>& poses, const RunSummary& summary,
                double azimuth_deg, double elevation_deg) {
  if (!std::isfinite(azimuth_deg) || !(elevation_deg >= -90.0 && elevation_deg <= 90.0)) {
    throw InvalidArgument("viewpoint: elevation = " + fmt_num(elevation_deg) + " must be in [-90, 90] degrees");
  }
  if (poses.size() < 2) throw InvalidArgument("the run has fewer than 2 poses: nothing to draw");
  const fs::path html = dir / run_files::kReport;
  viz::write_report(html, runfolder::report_input(dir, poses, summary, azimuth_deg, elevation_deg));
  return html;
}

}  // namespace nav4d::jobs
