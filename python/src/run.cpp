/// @file
/// @brief nav4d.run: `nav4d run` as one call (jobs::run), the summary as a dict and the 4D
/// trajectory as a structured array.
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <cstdlib>
#include <filesystem>
#include <system_error>

#include "bindings.hpp"
#include "nav4d/jobs/jobs.hpp"
#include "nav4d/sim/motion_simulator.hpp"

namespace nav4d::python {

namespace {

namespace fs = std::filesystem;

constexpr const char* kRunKeys =
    "smooth, report, perception, vision, use_gnss, use_speed, gnss_file, gnss_latency_s, camera_time_offset_s, "
    "estimate_camera_offset, warm_start, groundtruth, rate_hz, seed, duration_s, motion";

/// A folder of its own under the system's temporary directory, removed with this object.
class TemporaryFolder {
 public:
  TemporaryFolder() {
    std::string pattern = (fs::temp_directory_path() / "nav4d-run-XXXXXX").string();
    if (mkdtemp(pattern.data()) == nullptr) throw IoError("cannot create a temporary folder like " + pattern);
    path_ = pattern;
  }
  ~TemporaryFolder() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  TemporaryFolder(const TemporaryFolder&) = delete;
  TemporaryFolder& operator=(const TemporaryFolder&) = delete;
  [[nodiscard]] const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

py::object run(const std::optional<fs::path>& recording, const std::optional<fs::path>& out, const py::kwargs& kwargs) {
  py::dict k(kwargs);
  jobs::RunOptions o;
  o.settings = positioner_settings(k);
  o.recording = recording;
  if (const auto v = take<bool>(k, "smooth")) o.smooth = *v;
  o.report = out.has_value();  // pictures only where they are kept
  if (const auto v = take<bool>(k, "report")) o.report = *v;
  if (const auto v = take<bool>(k, "perception")) o.perception = o.default_stereo = *v;
  if (const auto v = take<bool>(k, "vision")) o.vision = *v;
  if (const auto v = take<bool>(k, "use_gnss")) o.use_gnss = *v;
  if (const auto v = take<bool>(k, "use_speed")) o.gnss.use_speed = *v;
  if (const auto v = take<std::string>(k, "gnss_file")) o.gnss_file = *v;
  if (const auto v = take<double>(k, "gnss_latency_s")) o.gnss.latency_s = *v;
  if (const auto v = take<double>(k, "camera_time_offset_s")) o.camera_time_offset_s = *v;
  if (const auto v = take<bool>(k, "estimate_camera_offset")) o.vio.estimate_time_offset = *v;
  if (const auto v = take<bool>(k, "warm_start")) o.vio.warm_start = *v;
  if (const auto v = take<std::string>(k, "groundtruth")) o.groundtruth = *v;
  if (const auto v = take<double>(k, "rate_hz")) o.read.rate_hz = *v;
  if (const auto v = take<std::uint64_t>(k, "seed")) o.default_walk.seed = *v;
  if (const auto v = take<double>(k, "duration_s")) o.default_walk.duration_s = *v;
  if (const auto v = take<std::string>(k, "motion"); v && *v != "walk") {
    sim::MotionSettings ms;
    ms.kind = sim::parse_motion_kind(*v);
    ms.seed = o.default_walk.seed;
    ms.duration_s = o.default_walk.duration_s;
    o.default_motion = ms;
  }
  reject_unknown(k, "run()", std::string(kRunKeys) + ", " + kPositionerKeys);

  std::optional<TemporaryFolder> scratch;
  if (out) {
    o.out_dir = *out;
  } else {
    scratch.emplace();
    o.out_dir = scratch->path();
  }
  jobs::RunResult r;
  {
    py::gil_scoped_release release;
    r = jobs::run(o);
  }
  py::dict d;
  d["summary"] = py::module_::import("json").attr("loads")(runfolder::to_json(r.summary).dump());
  d["trajectory"] = poses_to_array(r.poses);
  if (out) {
    py::dict files;
    files["trajectory_tum"] = r.trajectory_tum;
    files["trajectory4d_csv"] = r.trajectory4d_csv;
    files["summary_json"] = r.summary_json;
    if (r.groundtruth_tum) files["groundtruth_tum"] = *r.groundtruth_tum;
    if (r.landmarks_ply) files["landmarks_ply"] = *r.landmarks_ply;
    if (r.geodetic_csv) files["geodetic_csv"] = *r.geodetic_csv;
    if (r.report_html) files["report_html"] = *r.report_html;
    d["files"] = files;
  } else {
    d["files"] = py::dict();
  }
  return d;
}

}  // namespace

void bind_run(py::module_& m) {
  const std::string doc =
      std::string(
          "nav4d run as one call: reads (or, without a recording, simulates the built-in walk), positions in 4D "
          "(visual-inertial with cameras, GNSS-inertial with fixes), scores against truth. Returns a dict: summary "
          "(summary.json's content), trajectory (POSE_DTYPE array), files (paths written). out: the output folder "
          "(None: a temporary one, removed after, and no report). Settings as keywords: ") +
      kRunKeys + ", and the positioner's: " + kPositionerKeys + ".";
  m.def("run", &run, py::arg("recording") = py::none(), py::arg("out") = py::none(), doc.c_str());
}

}  // namespace nav4d::python
