/// @file
/// @brief `nav4d report`.
#include "nav4d/jobs/report_job.hpp"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>

#include "nav4d/core/atomic_file.hpp"
#include "nav4d/core/error.hpp"
#include "nav4d/core/format.hpp"
#include "nav4d/io/trajectory_io.hpp"
#include "nav4d/jobs/jobs.hpp"
#include "nav4d/viz/canvas.hpp"
#include "nav4d/viz/pictures.hpp"
#include "nav4d/viz/report.hpp"

namespace nav4d::jobs {
namespace fs = std::filesystem;
using nlohmann::json;

bool is_run_folder(const fs::path& dir) { return fs::exists(dir / "trajectory4d.csv"); }

fs::path report(const fs::path& dir, double azimuth_deg, double elevation_deg) {
  (void)viz::pdf_creation_date();  // a malformed SOURCE_DATE_EPOCH stops before anything is drawn
  const fs::path traj = dir / "trajectory4d.csv";
  if (!is_run_folder(dir))
    throw IoError("'" + dir.string() + "' holds no trajectory4d.csv: is it the --out folder of nav4d run?");
  const std::vector<imu::Pose4D> poses = io::read_trajectory4d(traj);
  if (poses.size() < 2) throw InvalidArgument(traj.string() + " has fewer than 2 poses: nothing to draw");
  const json summary = fs::exists(dir / "summary.json") ? read_json(dir / "summary.json") : json::object();
  return report(dir, poses, summary, azimuth_deg, elevation_deg);
}

fs::path report(const fs::path& dir, const std::vector<imu::Pose4D>& poses, const json& summary, double azimuth_deg,
                double elevation_deg) {
  if (!std::isfinite(azimuth_deg) || !(elevation_deg >= -90.0 && elevation_deg <= 90.0)) {
    throw InvalidArgument("viewpoint: elevation = " + fmt_num(elevation_deg) + " must be in [-90, 90] degrees");
  }
  if (poses.size() < 2) throw InvalidArgument("the run has fewer than 2 poses: nothing to draw");
  const fs::path pics = dir / "pictures";
  ensure_directory(pics);
  const auto samples = viz::report_samples(poses, 400);
  viz::SchlingelOptions so;
  if (summary.contains("settings") && summary["settings"].contains("c_mps"))
    so.c = summary["settings"]["c_mps"].get<double>();
  viz::ReportInput in;
  in.title = "nav4d run: " + (summary.contains("recording")
                                  ? summary["recording"].value("source", std::string("built-in walk"))
                                  : std::string("run"));
  if (in.title == "nav4d run: ") in.title = "nav4d run: built-in simulated walk";
  in.summary = summary;
  in.pictures.push_back(viz::draw_schlingel(poses, samples, pics / "schlingel.svg", so));
  (void)viz::draw_schlingel(poses, samples, pics / "schlingel.pdf", so);
  (void)viz::draw_schlingel(poses, samples, pics / "schlingel.png", so);
  in.pictures.push_back(viz::draw_euclidean(poses, samples, pics / "euclidean.svg", viz::EuclideanView::kOblique,
                                            azimuth_deg, elevation_deg));
  in.pictures.push_back(viz::draw_euclidean(poses, samples, pics / "top.svg", viz::EuclideanView::kTop));
  in.pictures.push_back(viz::draw_euclidean(poses, samples, pics / "side.svg", viz::EuclideanView::kSide));
  in.pictures.push_back(viz::draw_time_series(poses, samples, pics / "timeseries.svg"));
  for (const std::size_t i : samples) {
    in.times.push_back(static_cast<double>(poses[i].t_ns - poses.front().t_ns) * 1e-9);
    in.positions.push_back(poses[i].p);
  }
  viz::ImageSection depth{"Depth", {}};
  for (const auto& [name, title] :
       {std::pair{"left.png", "left image (rectified)"}, std::pair{"disparity.png", "disparity [px]"},
        std::pair{"depth_preview.png", "depth [m]"}}) {
    if (fs::exists(dir / "stereo" / name)) depth.images.emplace_back(title, dir / "stereo" / name);
  }
  in.image_sections.push_back(std::move(depth));
  // A plan written into the run's folder (nav4d plan ... --out RUN/plan) joins the report.
  const fs::path plan_dir = dir / kRunPlanFolder;
  if (fs::exists(plan_dir / "plan.json")) {
    const json plan = read_json(plan_dir / "plan.json");
    if (!plan.is_object() || !plan.contains("found") || !plan.at("found").is_boolean()) {
      throw ParseError((plan_dir / "plan.json").string(), 0, "found",
                       "expected true or false (a plan.json of nav4d plan)");
    }
    json figures = {{"found", plan.at("found")}};
    for (const char* k : {"travel_time_s", "length_m", "expansions", "planning_ms", "min_clearance_static_m",
                          "min_clearance_dynamic_m", "reason"}) {
      if (plan.contains(k)) figures[k] = plan.at(k);
    }
    in.summary["plan"] = figures;
    if (figures["found"].get<bool>()) {
      in.image_sections.push_back(
          {"Space-time plan",
           {{"the plan among the moving obstacles (x-y, time as colour)", plan_dir / "plan_xy.svg"},
            {"world lines: x-t and y-t with the obstacles' tubes", plan_dir / "plan_xt.svg"}}});
    }
  }
  // Perception: the written frames follow the timeline.
  if (fs::exists(dir / "perception" / "frames.json")) {
    const json frames = read_json(dir / "perception" / "frames.json");
    const std::vector<std::pair<const char*, const char*>> kinds = {
        {"left.png", "left image"},
        {"residual.png", "dynamic depth map: measured - predicted depth"},
        {"moving_mask.png", "moving regions"},
        {"sensor_map.png", "sensor map: change relative to the sensor"},
        {"sensor_map_unexplained.png", "sensor map: change not explained by ego-motion"}};
    for (const auto& k : kinds) in.timed_titles.emplace_back(k.second);
    for (const auto& f : frames) {
      const fs::path fd = dir / "perception" / "frames" / std::to_string(f.at("frame").get<int>());
      std::vector<fs::path> files;
      for (const auto& k : kinds) files.push_back(fd / k.first);
      in.timed.emplace_back(static_cast<double>(f.at("t_ns").get<std::int64_t>() - poses.front().t_ns) * 1e-9, files);
    }
  }
  const fs::path html = dir / "report.html";
  viz::write_report(html, in);
  return html;
}

}  // namespace nav4d::jobs
