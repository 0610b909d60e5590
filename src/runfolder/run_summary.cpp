/// @file
/// @brief summary.json: the typed run summary to and from JSON, one section next to the other.
#include "nav4d/runfolder/run_summary.hpp"

#include <algorithm>
#include <type_traits>

#include "nav4d/core/error.hpp"
#include "nav4d/core/format.hpp"
#include "nav4d/core/parse.hpp"

namespace nav4d::runfolder {
using nlohmann::json;

namespace {

/// Reads fields of one JSON object; absent or null fields keep the target's value.
class Fields {
 public:
  Fields(const json* j, const std::string& file, std::string path) : j_(j), file_(file), path_(std::move(path)) {}
  [[nodiscard]] bool has(const char* key) const {
    return j_ && j_->is_object() && j_->contains(key) && !j_->at(key).is_null();
  }
  [[nodiscard]] Fields at(const char* key) const {
    return {has(key) ? &j_->at(key) : nullptr, file_, path_ + key + "."};
  }
  template <class T>
  void get(const char* key, T& out) const {
    if (!has(key)) return;
    try {
      out = j_->at(key).get<T>();
    } catch (const json::exception&) {
      throw ParseError(file_, 0, path_ + key, "has the wrong type: " + j_->at(key).dump());
    }
  }
  template <class T>
  void get(const char* key, std::optional<T>& out) const {
    if (!has(key)) return;
    T v{};
    get(key, v);
    out = std::move(v);
  }
  [[nodiscard]] const json* raw() const { return j_; }

 private:
  const json* j_;
  const std::string& file_;
  std::string path_;
};

eval::ErrorStats stats_from(const Fields& f) {
  eval::ErrorStats s;
  f.get("rmse", s.rmse);
  f.get("mean", s.mean);
  f.get("median", s.median);
  f.get("std", s.std);
  f.get("min", s.min);
  f.get("max", s.max);
  f.get("count", s.count);
  return s;
}

json accuracy_json(const AccuracyInfo& a) {
  json acc;
  if (a.se3) acc = to_json(*a.se3);
  if (a.ate_posyaw_m) acc["ate_posyaw_m"] = to_json(*a.ate_posyaw_m);
  if (a.ate_posyaw_percent_of_distance) acc["ate_posyaw_percent_of_distance"] = *a.ate_posyaw_percent_of_distance;
  for (const auto& [d, seg] : a.rpe_percent_by_distance)
    acc["rpe_percent_by_distance"][fmt_num(d) + "m"] = to_json(seg);
  if (a.end_drift_percent_of_distance) acc["end_drift_percent_of_distance"] = *a.end_drift_percent_of_distance;
  if (a.error) acc["error"] = *a.error;
  if (a.orientation) {
    acc["orientation_deg"] = {{"total_rmse", a.orientation->total_deg.rmse},
                              {"heading_rmse", a.orientation->heading_deg.rmse},
                              {"inclination_rmse", a.orientation->inclination_deg.rmse},
                              {"scored_samples", a.orientation->total_deg.count}};
    if (a.orientation->heading_offset_deg) {
      acc["orientation_deg"]["heading_offset_removed_deg"] = *a.orientation->heading_offset_deg;
    }
  }
  if (a.orientation_error) acc["orientation_error"] = *a.orientation_error;
  if (a.scored_every_s) acc["scored_every_s"] = *a.scored_every_s;
  return acc;
}

AccuracyInfo accuracy_from(const Fields& f, const std::string& file) {
  AccuracyInfo a;
  if (f.has("ate_m")) {
    eval::TrajectoryErrors e;
    std::string alignment = "se3";
    f.get("alignment", alignment);
    try {
      e.alignment = eval::parse_alignment(alignment);
    } catch (const InvalidArgument& ex) {
      throw ParseError(file, 0, "accuracy.alignment", ex.what());
    }
    f.get("matched_poses", e.matched);
    f.get("gt_length_m", e.gt_length_m);
    f.get("scale", e.transform.s);
    e.ate_m = stats_from(f.at("ate_m"));
    e.ate_rot_deg = stats_from(f.at("ate_rot_deg"));
    f.get("rpe_delta_s", e.rpe_delta_s);
    e.rpe_trans_m = stats_from(f.at("rpe_trans_m"));
    e.rpe_rot_deg = stats_from(f.at("rpe_rot_deg"));
    a.se3 = e;
  }
  if (f.has("ate_posyaw_m")) a.ate_posyaw_m = stats_from(f.at("ate_posyaw_m"));
  f.get("ate_posyaw_percent_of_distance", a.ate_posyaw_percent_of_distance);
  if (const Fields seg = f.at("rpe_percent_by_distance"); seg.raw() && seg.raw()->is_object()) {
    for (const auto& [key, unused] : seg.raw()->items()) {
      std::string d = key;
      if (!d.empty() && d.back() == 'm') d.pop_back();
      const std::optional<double> m = parse_double(d);
      if (!m) throw ParseError(file, 0, "accuracy.rpe_percent_by_distance." + key, "expected a length such as 2m");
      a.rpe_percent_by_distance.emplace_back(*m, stats_from(seg.at(key.c_str())));
    }
    std::sort(a.rpe_percent_by_distance.begin(), a.rpe_percent_by_distance.end(),
              [](const auto& x, const auto& y) { return x.first < y.first; });
  }
  f.get("end_drift_percent_of_distance", a.end_drift_percent_of_distance);
  f.get("error", a.error);
  if (const Fields o = f.at("orientation_deg"); o.raw()) {
    eval::OrientationErrors e;
    o.get("total_rmse", e.total_deg.rmse);
    o.get("heading_rmse", e.heading_deg.rmse);
    o.get("inclination_rmse", e.inclination_deg.rmse);
    o.get("scored_samples", e.total_deg.count);
    o.get("heading_offset_removed_deg", e.heading_offset_deg);
    e.heading_deg.count = e.inclination_deg.count = e.total_deg.count;
    a.orientation = e;
  }
  f.get("orientation_error", a.orientation_error);
  f.get("scored_every_s", a.scored_every_s);
  return a;
}

/// A section with a visit() list of its fields (GnssInfo, IndoorInfo) as JSON: optionals only
/// when set.
template <class Info>
json visited_json(const Info& info) {
  json g = json::object();
  Info::visit(info, [&](const char* key, const auto& v) {
    using T = std::decay_t<decltype(v)>;
    if constexpr (std::is_same_v<T, std::optional<double>>) {
      if (v) g[key] = *v;
    } else {
      g[key] = v;
    }
  });
  return g;
}

/// The same section read back; absent fields keep their defaults.
template <class Info>
Info visited_from(const Fields& f) {
  Info info;
  Info::visit(info, [&](const char* key, auto& v) { f.get(key, v); });
  return info;
}

}  // namespace

json to_json(const eval::ErrorStats& s) {
  return {{"rmse", s.rmse}, {"mean", s.mean}, {"median", s.median}, {"std", s.std},
          {"min", s.min},   {"max", s.max},   {"count", s.count}};
}

json to_json(const eval::TrajectoryErrors& e) {
  return {{"alignment", eval::to_string(e.alignment)},
          {"matched_poses", e.matched},
          {"gt_length_m", e.gt_length_m},
          {"scale", e.transform.s},
          {"ate_m", to_json(e.ate_m)},
          {"ate_percent_of_distance", e.ate_percent_of_distance()},
          {"ate_rot_deg", to_json(e.ate_rot_deg)},
          {"rpe_delta_s", e.rpe_delta_s},
          {"rpe_trans_m", to_json(e.rpe_trans_m)},
          {"rpe_rot_deg", to_json(e.rpe_rot_deg)}};
}

AccuracyInfo accuracy_info(const eval::RunAccuracy& a) {
  AccuracyInfo i;
  i.se3 = a.se3;
  if (a.posyaw) {
    i.ate_posyaw_m = a.posyaw->ate_m;
    i.ate_posyaw_percent_of_distance = a.posyaw->ate_percent_of_distance();
  }
  if (a.drift) {
    for (const auto& [d, seg] : a.drift->rpe_percent) {
      if (seg.count > 0) i.rpe_percent_by_distance.emplace_back(d, seg);
    }
    i.end_drift_percent_of_distance = a.drift->end_drift_percent;
  }
  i.error = a.error;
  i.orientation = a.orientation;
  i.orientation_error = a.orientation_error;
  return i;
}

json to_json(const RunSummary& s) {
  const auto& r = s.recording;
  const auto& e = s.estimator;
  const auto& st = s.settings;
  json j = {
      {"nav4d_version", s.nav4d_version},
      {"recording",
       {{"source", r.source},
        {"format", r.format},
        {"imu_rate_hz", r.imu_rate_hz},
        {"imu_samples", r.imu_samples},
        {"mag_samples", r.mag_samples},
        {"truth_samples", r.truth_samples}}},
      {"warnings", s.warnings},
      {"duration_s", s.duration_s},
      {"samples", s.samples},
      {"distance_m", s.distance_m},
      {"top_speed_mps", s.top_speed_mps},
      {"top_speed_t_s", s.top_speed_t_s},
      {"gamma_min", s.gamma_min},
      {"gamma_max", s.gamma_max},
      {"share_at_rest", s.share_at_rest},
      {"repairs",
       {{"exact_duplicates_dropped", s.repairs.exact_duplicates_dropped},
        {"gaps", s.repairs.gaps},
        {"longest_gap_s", s.repairs.longest_gap_s},
        {"mag_samples_dropped", s.repairs.mag_samples_dropped},
        {"junk_rows_skipped", s.repairs.junk_rows_skipped}}},
      {"rejected",
       {{"zupt_rejected", e.zupt_rejected},
        {"zupt_forced", e.zupt_forced},
        {"accel_rejected", e.accel_rejected},
        {"mag_rejected", e.mag_rejected},
        {"superluminal_clamped", e.superluminal_clamped}}},
      {"updates",
       {{"zupt", e.zupt_updates},
        {"gravity", e.gravity_updates},
        {"mag_used", e.mag_used},
        {"gap_resets", e.gap_resets},
        {"longest_gap_reset_s", e.longest_gap_reset_s}}},
      {"alignment",
       {{"accel_std_mps2", e.align_accel_std_mps2},
        {"gyro_std_radps", e.align_gyro_std_radps},
        {"stationary", e.align_stationary},
        {"noise_source", e.noise_source},
        {"magnetometer", e.magnetometer}}},
      {"settings",
       {{"c_mps", st.c_mps},
        {"tau_reading", st.tau_reading},
        {"superluminal", st.superluminal},
        {"world_frame", st.world_frame},
        {"mode", st.mode},
        {"align_s", st.align_s},
        {"use_mag", st.use_mag},
        {"cov_block", st.cov_block},
        {"smooth", st.smooth},
        {"stationary",
         {{"window_s", st.stationary_window_s},
          {"hold_in", st.stationary_hold_in},
          {"threshold", st.stationary_threshold}}},
        {"zupt_sigma_mps", st.zupt_sigma_mps},
        {"mag_heading_sigma_rad", st.mag_heading_sigma_rad}}},
      {"smoothed", s.smoothed},
  };
  if (s.vio) {
    const VioInfo& v = *s.vio;
    j["vio"] = {{"frames", v.frames},
                {"frames_used", v.frames_used},
                {"frames_unreadable", v.frames_unreadable},
                {"frames_unmatched", v.frames_unmatched},
                {"frames_missing", v.frames_missing},
                {"median_tracks_per_frame", v.median_tracks_per_frame},
                {"median_stereo_matches_per_frame", v.median_stereo_matches_per_frame},
                {"tracks_lost", v.tracks_lost},
                {"rejected_ransac", v.rejected_ransac},
                {"rejected_gate", v.rejected_gate},
                {"landmarks", v.landmarks},
                {"anchors", v.anchors},
                {"initialisation", v.initialisation},
                {"initialised_t_s", v.initialised_t_s},
                {"camera_time_offset_s", v.camera_time_offset_s},
                {"camera_time_offset_estimated", v.camera_time_offset_estimated},
                {"camera_time_offset_sigma_s", v.camera_time_offset_sigma_s},
                {"ms_per_frame_median", v.ms_per_frame_median},
                {"ms_stages_median",
                 {{"pyramid", v.ms_pyramid},
                  {"temporal", v.ms_temporal},
                  {"detect", v.ms_detect},
                  {"stereo", v.ms_stereo},
                  {"update", v.ms_update}}},
                {"span_s", {v.span_s.first, v.span_s.second}}};
  }
  if (s.gnss) j["gnss"] = visited_json(*s.gnss);
  if (s.indoor) j["indoor"] = visited_json(*s.indoor);
  if (s.accuracy) j["accuracy"] = accuracy_json(*s.accuracy);
  if (s.stereo) j["stereo"] = *s.stereo;
  if (s.perception) j["perception"] = *s.perception;
  j["timing_ms"] = {{"read", s.timing.read_ms},
                    {"estimate", s.timing.estimate_ms},
                    {"write", s.timing.write_ms},
                    {"total", s.timing.total_ms}};
  return j;
}

RunSummary run_summary_from_json(const json& j, const std::string& file) {
  if (!j.is_object()) throw ParseError(file, 0, "", "expected a JSON object (a summary.json of nav4d run)");
  const Fields f(&j, file, "");
  RunSummary s;
  f.get("nav4d_version", s.nav4d_version);
  {
    const Fields r = f.at("recording");
    r.get("source", s.recording.source);
    r.get("format", s.recording.format);
    r.get("imu_rate_hz", s.recording.imu_rate_hz);
    r.get("imu_samples", s.recording.imu_samples);
    r.get("mag_samples", s.recording.mag_samples);
    r.get("truth_samples", s.recording.truth_samples);
  }
  f.get("warnings", s.warnings);
  f.get("duration_s", s.duration_s);
  f.get("samples", s.samples);
  f.get("distance_m", s.distance_m);
  f.get("top_speed_mps", s.top_speed_mps);
  f.get("top_speed_t_s", s.top_speed_t_s);
  f.get("gamma_min", s.gamma_min);
  f.get("gamma_max", s.gamma_max);
  f.get("share_at_rest", s.share_at_rest);
  {
    const Fields r = f.at("repairs");
    r.get("exact_duplicates_dropped", s.repairs.exact_duplicates_dropped);
    r.get("gaps", s.repairs.gaps);
    r.get("longest_gap_s", s.repairs.longest_gap_s);
    r.get("mag_samples_dropped", s.repairs.mag_samples_dropped);
    r.get("junk_rows_skipped", s.repairs.junk_rows_skipped);
  }
  {
    EstimatorCounts& e = s.estimator;
    const Fields rj = f.at("rejected");
    rj.get("zupt_rejected", e.zupt_rejected);
    rj.get("zupt_forced", e.zupt_forced);
    rj.get("accel_rejected", e.accel_rejected);
    rj.get("mag_rejected", e.mag_rejected);
    rj.get("superluminal_clamped", e.superluminal_clamped);
    const Fields u = f.at("updates");
    u.get("zupt", e.zupt_updates);
    u.get("gravity", e.gravity_updates);
    u.get("mag_used", e.mag_used);
    u.get("gap_resets", e.gap_resets);
    u.get("longest_gap_reset_s", e.longest_gap_reset_s);
    const Fields a = f.at("alignment");
    a.get("accel_std_mps2", e.align_accel_std_mps2);
    a.get("gyro_std_radps", e.align_gyro_std_radps);
    a.get("stationary", e.align_stationary);
    a.get("noise_source", e.noise_source);
    a.get("magnetometer", e.magnetometer);
  }
  {
    RunSettings& st = s.settings;
    const Fields g = f.at("settings");
    g.get("c_mps", st.c_mps);
    g.get("tau_reading", st.tau_reading);
    g.get("superluminal", st.superluminal);
    g.get("world_frame", st.world_frame);
    g.get("mode", st.mode);
    g.get("align_s", st.align_s);
    g.get("use_mag", st.use_mag);
    g.get("cov_block", st.cov_block);
    g.get("smooth", st.smooth);
    const Fields d = g.at("stationary");
    d.get("window_s", st.stationary_window_s);
    d.get("hold_in", st.stationary_hold_in);
    d.get("threshold", st.stationary_threshold);
    g.get("zupt_sigma_mps", st.zupt_sigma_mps);
    g.get("mag_heading_sigma_rad", st.mag_heading_sigma_rad);
  }
  f.get("smoothed", s.smoothed);
  if (f.has("vio")) {
    VioInfo v;
    const Fields g = f.at("vio");
    g.get("frames", v.frames);
    g.get("frames_used", v.frames_used);
    g.get("frames_unreadable", v.frames_unreadable);
    g.get("frames_unmatched", v.frames_unmatched);
    g.get("frames_missing", v.frames_missing);
    g.get("median_tracks_per_frame", v.median_tracks_per_frame);
    g.get("median_stereo_matches_per_frame", v.median_stereo_matches_per_frame);
    g.get("tracks_lost", v.tracks_lost);
    g.get("rejected_ransac", v.rejected_ransac);
    g.get("rejected_gate", v.rejected_gate);
    g.get("landmarks", v.landmarks);
    g.get("anchors", v.anchors);
    g.get("initialisation", v.initialisation);
    g.get("initialised_t_s", v.initialised_t_s);
    g.get("camera_time_offset_s", v.camera_time_offset_s);
    g.get("camera_time_offset_estimated", v.camera_time_offset_estimated);
    g.get("camera_time_offset_sigma_s", v.camera_time_offset_sigma_s);
    g.get("ms_per_frame_median", v.ms_per_frame_median);
    const Fields m = g.at("ms_stages_median");
    m.get("pyramid", v.ms_pyramid);
    m.get("temporal", v.ms_temporal);
    m.get("detect", v.ms_detect);
    m.get("stereo", v.ms_stereo);
    m.get("update", v.ms_update);
    g.get("span_s", v.span_s);
    s.vio = v;
  }
  if (f.has("gnss")) s.gnss = visited_from<GnssInfo>(f.at("gnss"));
  if (f.has("indoor")) s.indoor = visited_from<IndoorInfo>(f.at("indoor"));
  if (f.has("accuracy")) s.accuracy = accuracy_from(f.at("accuracy"), file);
  if (f.has("stereo")) s.stereo = j.at("stereo");
  if (f.has("perception")) s.perception = j.at("perception");
  {
    const Fields t = f.at("timing_ms");
    t.get("read", s.timing.read_ms);
    t.get("estimate", s.timing.estimate_ms);
    t.get("write", s.timing.write_ms);
    t.get("total", s.timing.total_ms);
  }
  return s;
}

}  // namespace nav4d::runfolder
