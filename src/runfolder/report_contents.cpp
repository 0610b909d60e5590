/// @file
/// @brief What a run's report shows: its key figures and pictures, from the run folder.
#include "nav4d/runfolder/report_contents.hpp"

#include <sstream>

#include "nav4d/core/atomic_file.hpp"
#include "nav4d/core/error.hpp"
#include "nav4d/core/json_file.hpp"
#include "nav4d/gnss/gnss_inertial.hpp"
#include "nav4d/io/trajectory_io.hpp"
#include "nav4d/runfolder/layout.hpp"
#include "nav4d/vio/vio.hpp"
#include "nav4d/viz/pictures.hpp"

namespace nav4d::runfolder {
namespace fs = std::filesystem;
using nlohmann::json;

std::string figure(double v, int precision, const std::string& unit) {
  std::ostringstream os;
  os.precision(precision);
  os << v << unit;
  return os.str();
}

namespace {

using Rows = std::vector<std::pair<std::string, std::string>>;

/// The key figures of a run.
Rows run_figures(const RunSummary& s) {
  Rows rows;
  rows.emplace_back("recording", s.recording.source.empty() ? "built-in simulated walk" : s.recording.source);
  rows.emplace_back("duration", figure(s.duration_s, 5, " s"));
  rows.emplace_back("samples", figure(static_cast<double>(s.samples), 8));
  rows.emplace_back("distance", figure(s.distance_m, 4, " m"));
  rows.emplace_back("top speed", figure(s.top_speed_mps, 4, " m/s"));
  rows.emplace_back("Γ max", figure(s.gamma_max, 6));
  rows.emplace_back("share at rest", figure(s.share_at_rest, 3));
  rows.emplace_back("c", figure(s.settings.c_mps, 10, " m/s"));
  if (s.accuracy && s.accuracy->se3) {
    rows.emplace_back("ATE RMSE (SE3 aligned)", figure(s.accuracy->se3->ate_m.rmse, 4, " m"));
    rows.emplace_back("ATE / distance", figure(s.accuracy->se3->ate_percent_of_distance(), 3, " %"));
    rows.emplace_back("orientation RMSE (SE3 aligned)", figure(s.accuracy->se3->ate_rot_deg.rmse, 3, " °"));
  }
  // Unaligned: the reference's world frame taken as the run's (right for simulated runs and
  // BROAD's protocol; a ground-truth file in a frame of its own differs in heading by its yaw).
  if (s.accuracy && s.accuracy->orientation) {
    rows.emplace_back("inclination RMSE (unaligned)", figure(s.accuracy->orientation->inclination_deg.rmse, 3, " °"));
    rows.emplace_back("orientation RMSE (unaligned)", figure(s.accuracy->orientation->total_deg.rmse, 3, " °"));
  }
  if (s.gnss) {
    rows.emplace_back("GNSS fixes used", figure(static_cast<double>(s.gnss->used), 8) + " of " +
                                             figure(static_cast<double>(s.gnss->fixes), 8));
    rows.emplace_back("GNSS latency (" + s.gnss->latency_source + ")", figure(s.gnss->latency_s, 3, " s"));
    if (s.gnss->horizontal_median_m) {
      rows.emplace_back(
          "horizontal error against the reference (median, p95)",
          figure(*s.gnss->horizontal_median_m, 3, " m") + ", " + figure(*s.gnss->horizontal_p95_m, 3, " m"));
    }
  }
  if (s.stereo) {
    const json& st = *s.stereo;
    if (st.contains("depth_error") && st["depth_error"].contains("median_rel") &&
        st["depth_error"]["median_rel"].is_number())
      rows.emplace_back("stereo: median relative depth error",
                        figure(st["depth_error"]["median_rel"].get<double>(), 3));
    if (st.contains("compute_ms") && st["compute_ms"].is_number())
      rows.emplace_back("stereo: matcher time", figure(st["compute_ms"].get<double>(), 4, " ms"));
  }
  rows.emplace_back("run time", figure(s.timing.total_ms, 5, " ms"));
  return rows;
}

/// The key figures of a plan joined to the run (its plan.json).
Rows plan_figures(const json& plan) {
  Rows rows;
  const auto add = [&](const char* key, const std::string& label, int precision, const std::string& unit) {
    if (plan.contains(key) && plan.at(key).is_number())
      rows.emplace_back(label, figure(plan.at(key).get<double>(), precision, unit));
  };
  if (plan.at("found").get<bool>()) {
    add("travel_time_s", "plan: travel time", 4, " s");
    add("length_m", "plan: length", 4, " m");
    add("expansions", "plan: expansions", 10, "");
    add("planning_ms", "plan: planning time", 3, " ms");
    add("min_clearance_dynamic_m", "plan: min clearance to obstacles", 3, " m");
  } else if (plan.contains("reason")) {
    const json& r = plan.at("reason");
    rows.emplace_back("plan", "no path: " + (r.is_string() ? r.get<std::string>() : r.dump()));
  }
  return rows;
}

}  // namespace

viz::ReportInput report_input(const fs::path& dir, const std::vector<imu::Pose4D>& poses, const RunSummary& summary,
                              double azimuth_deg, double elevation_deg) {
  const fs::path pics = dir / run_files::kPictures;
  ensure_directory(pics);
  const auto samples = viz::report_samples(poses, 400);
  viz::SchlingelOptions so;
  so.c = summary.settings.c_mps;
  viz::ReportInput in;
  in.title = "nav4d run: " +
             (summary.recording.source.empty() ? std::string("built-in simulated walk") : summary.recording.source);
  in.figures = run_figures(summary);
  namespace pf = picture_files;
  in.pictures.push_back(viz::draw_schlingel(poses, samples, pics / pf::kSchlingelSvg, so));
  (void)viz::draw_schlingel(poses, samples, pics / pf::kSchlingelPdf, so);
  (void)viz::draw_schlingel(poses, samples, pics / pf::kSchlingelPng, so);
  in.pictures.push_back(viz::draw_euclidean(poses, samples, pics / pf::kEuclidean, viz::EuclideanView::kOblique,
                                            azimuth_deg, elevation_deg));
  in.pictures.push_back(viz::draw_euclidean(poses, samples, pics / pf::kTop, viz::EuclideanView::kTop));
  in.pictures.push_back(viz::draw_euclidean(poses, samples, pics / pf::kSide, viz::EuclideanView::kSide));
  in.pictures.push_back(viz::draw_time_series(poses, samples, pics / pf::kTimeSeries));
  // GPS as the reference: the track over the fixes, and against the reference where there is one.
  if (const fs::path fixes_file = dir / run_files::kGnssFixes; fs::exists(fixes_file)) {
    std::vector<viz::FixMark> marks;
    for (const auto& f : gnss::read_fixes_csv(fixes_file))
      marks.push_back({static_cast<double>(f.t_ns) * 1e-9, f.p_enu, f.used});
    std::vector<Eigen::Vector3d> ref;
    std::vector<double> ref_t;
    if (const fs::path gt = dir / run_files::kGroundTruthTum; fs::exists(gt)) {
      for (const auto& p : io::read_trajectory(gt)) {
        ref.push_back(p.p);
        ref_t.push_back(static_cast<double>(p.t_ns) * 1e-9);
      }
    }
    in.pictures.push_back(viz::draw_gnss(poses, marks, ref, ref_t, pics / pf::kGnss));
  }
  for (const std::size_t i : samples) {
    in.times.push_back(static_cast<double>(poses[i].t_ns - poses.front().t_ns) * 1e-9);
    in.positions.push_back(poses[i].p);
  }
  // With vision: the visual fixed points in the 3-D view (at most 20 000 of them, evenly).
  if (const fs::path lm = dir / run_files::kLandmarks; fs::exists(lm)) {
    const std::vector<Eigen::Vector3d> all = vio::read_landmark_positions(lm);
    const std::size_t step = all.size() / 20000 + 1;
    for (std::size_t i = 0; i < all.size(); i += step) in.landmarks.push_back(all[i]);
  }
  if (const fs::path magmap = pics / pf::kMagmap; fs::exists(magmap)) {
    in.image_sections.push_back({"Magnetic map", {{std::string(pf::kMagmap.caption), magmap}}});
  }
  viz::ImageSection depth{"Depth", {}};
  for (const RunFile& f : {stereo_files::kLeft, stereo_files::kDisparityPng, stereo_files::kDepthPreview}) {
    const fs::path file = dir / run_files::kStereo / f;
    if (fs::exists(file)) depth.images.emplace_back(std::string(f.caption), file);
  }
  in.image_sections.push_back(std::move(depth));
  // A plan written into the run's folder (nav4d plan ... --out RUN/plan) joins the report.
  const fs::path plan_dir = dir / run_files::kPlan;
  if (const fs::path plan_file = plan_dir / plan_files::kPlanJson; fs::exists(plan_file)) {
    const json plan = read_json(plan_file);
    if (!plan.is_object() || !plan.contains("found") || !plan.at("found").is_boolean()) {
      throw ParseError(plan_file.string(), 0, "found", "expected true or false (a plan.json of nav4d plan)");
    }
    const Rows rows = plan_figures(plan);
    in.figures.insert(in.figures.end(), rows.begin(), rows.end());
    if (plan.at("found").get<bool>()) {
      in.image_sections.push_back({"Space-time plan",
                                   {{std::string(plan_files::kPlanXy.caption), plan_dir / plan_files::kPlanXy},
                                    {std::string(plan_files::kPlanXt.caption), plan_dir / plan_files::kPlanXt}}});
    }
  }
  // Perception: the written frames follow the timeline.
  const fs::path perception = dir / run_files::kPerception;
  if (fs::exists(perception / perception_files::kFramesJson)) {
    const json frames = read_json(perception / perception_files::kFramesJson);
    namespace pe = perception_files;
    const std::vector<RunFile> kinds = {pe::kLeft, pe::kResidual, pe::kMovingMask, pe::kSensorMap,
                                        pe::kSensorMapUnexplained};
    for (const auto& k : kinds) in.timed_titles.emplace_back(k.caption);
    for (const auto& f : frames) {
      const fs::path fd = perception / pe::kFrames / std::to_string(f.at("frame").get<int>());
      std::vector<fs::path> files;
      for (const auto& k : kinds) files.push_back(fd / k);
      in.timed.emplace_back(static_cast<double>(f.at("t_ns").get<std::int64_t>() - poses.front().t_ns) * 1e-9, files);
    }
  }
  return in;
}

}  // namespace nav4d::runfolder
