/// @file
/// @brief Perception jobs.
#include "nav4d/jobs/perception_job.hpp"

#include <algorithm>

#include "nav4d/core/atomic_file.hpp"
#include "nav4d/core/error.hpp"
#include "nav4d/core/format.hpp"
#include "nav4d/io/camera_io.hpp"
#include "nav4d/jobs/jobs.hpp"
#include "nav4d/perception/truth_score.hpp"
#include "nav4d/runfolder/layout.hpp"
#include "nav4d/runfolder/perception_folder.hpp"
#include "nav4d/sim/perception_scene.hpp"
#include "nav4d/stereo/rectification.hpp"

namespace nav4d::jobs {
namespace fs = std::filesystem;
namespace pe = runfolder::perception_files;
using nlohmann::json;

json perceive_simulated(const imu::Recording& walk, const std::vector<imu::Pose4D>& trajectory, const fs::path& dir,
                        const PerceptionOptions& o) {
  if (walk.truth.size() < 2) throw InvalidArgument("the simulated perception needs the walk's ground truth");
  const std::vector<imu::Pose4D> truth = imu::poses_of(walk.truth);
  const sim::PerceptionScene world = sim::perception_scene(truth.front().p, truth.front().q_world_body);
  // depth >= f B / 96 = 0.66 m
  perception::Perceiver perceiver(world.rig.calib(), perception::perception_matcher_settings(), o.settings);
  runfolder::PerceptionFolder folder(dir, perceiver, o.every);
  const std::int64_t t_first = truth.front().t_ns + 2'500'000'000LL;
  const int n_frames = o.max_frames ? static_cast<int>(o.max_frames) : 21;
  perception::TruthTally tally;
  for (int k = 0; k < n_frames; ++k) {
    const std::int64_t t = t_first + static_cast<std::int64_t>(k) * 200'000'000LL;  // 5 Hz
    if (t > truth.back().t_ns || t > trajectory.back().t_ns) break;
    const double ts = static_cast<double>(t - truth.front().t_ns) * 1e-9;
    const sim::RenderedPair rp =
        world.render(imu::pose_at(truth, t, world.t_body_cam).t_world_sensor, ts, static_cast<std::uint64_t>(k + 1));
    const imu::PoseAt est = imu::pose_at(trajectory, t, world.t_body_cam);
    const perception::FrameResult& r = folder.push(t, t, rp.left, rp.right, est.t_world_sensor, est.v_world);
    if (r.has_previous) {
      // Exact truth: which pixels see a moving sphere, and every pixel's world velocity.
      tally.add(perception::score_frame(r, rp.object_id, [&](std::uint16_t id) { return world.moving_velocity(id); }));
    }
  }
  json j = folder.finish(o.settings.c);
  j["source"] = "simulated room with two moving spheres along the built-in walk (t = 2.5 .. 6.5 s, 5 Hz, 480x360)";
  j["truth"] = runfolder::to_json(tally);
  return j;
}

struct AslPerception::Impl {
  std::filesystem::path recording;
  stereo::Rectifier rect;
  std::unique_ptr<perception::Perceiver> perceiver;
  std::unique_ptr<stereo::PairReader> reader;
  std::unique_ptr<perception::MatchAhead> ahead;
  std::size_t missing = 0;  ///< data.csv rows (either camera) whose image file is absent
  bool ran = false;
};

AslPerception::AslPerception(const fs::path& recording, const PerceptionOptions& o,
                             std::shared_ptr<stereo::SharedPairs> shared) {
  const fs::path root = io::find_stereo_root(recording);
  const io::CameraFolder cam0 = io::read_camera_folder(root / "cam0");
  const io::CameraFolder cam1 = io::read_camera_folder(root / "cam1");
  impl_ = std::make_unique<Impl>(Impl{recording, stereo::asl_rectifier(root, cam0, cam1), {}, {}, {}, 0, false});
  impl_->perceiver = std::make_unique<perception::Perceiver>(impl_->rect.calib(),
                                                             perception::perception_matcher_settings(), o.settings);
  // Every pair in time order: which of them lie within the trajectory is known once it is.
  std::vector<stereo::PairReader::Frame> frames = stereo::matched_frames(cam0, cam1);
  impl_->missing = cam0.missing_images + cam1.missing_images;
  impl_->reader = std::make_unique<stereo::PairReader>(impl_->rect, std::move(frames), std::move(shared), 1);
  impl_->ahead = std::make_unique<perception::MatchAhead>(
      impl_->perceiver->matcher(), [r = impl_->reader.get()] { return r->next(); }, o.match_ahead);
}

AslPerception::~AslPerception() = default;  // the matching thread stops before the reader goes

json AslPerception::run(const std::vector<imu::Pose4D>& trajectory, const fs::path& dir, const PerceptionOptions& o) {
  const fs::path& recording = impl_->recording;
  if (impl_->ran) throw InvalidArgument("the perception of '" + recording.string() + "' has run already");
  impl_->ran = true;
  if (trajectory.empty()) throw InvalidArgument("perception of '" + recording.string() + "' needs a trajectory");
  runfolder::PerceptionFolder folder(dir, *impl_->perceiver, o.every);
  std::size_t outside = 0;
  std::vector<std::string> unreadable;
  const auto offset = static_cast<std::int64_t>(std::llround(o.time_offset_s * 1e9));
  const Eigen::Isometry3d t_body_cam = impl_->rect.t_body_rectified();
  std::size_t seen = 0;
  while (auto next = impl_->ahead->next()) {
    ++seen;
    const std::int64_t t_imu = next->t_ns + offset;
    if (t_imu > trajectory.back().t_ns) {
      outside += impl_->reader->size() - seen + 1;  // this pair and all after it
      break;
    }
    if (t_imu < trajectory.front().t_ns) {
      ++outside;
      continue;
    }
    if (!next->unreadable.empty()) {
      // A corrupt or truncated image: the pair is skipped and named in the summary.
      unreadable.push_back(next->unreadable.string());
      continue;
    }
    const imu::PoseAt pose = imu::pose_at(trajectory, t_imu, t_body_cam);
    (void)folder.push(std::move(next->frame), t_imu, pose.t_world_sensor, pose.v_world);
    if (o.max_frames && folder.frames() >= o.max_frames) break;
  }
  if (folder.frames() == 0)
    throw NoResult("no stereo frame of '" + recording.string() + "' lies within the trajectory (time offset " +
                   fmt_num(o.time_offset_s) + " s)");
  json j = folder.finish(o.settings.c);
  j["source"] = recording.string();
  j["frames_outside_trajectory"] = outside;
  j["unreadable_images"] = unreadable;
  j["missing_images"] = impl_->missing;
  return j;
}

json perceive_asl(const fs::path& recording, const std::vector<imu::Pose4D>& trajectory, const fs::path& dir,
                  const PerceptionOptions& o) {
  return AslPerception(recording, o).run(trajectory, dir, o);
}

}  // namespace nav4d::jobs
