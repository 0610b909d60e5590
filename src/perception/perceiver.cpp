/// @file
/// @brief Perception over time: the stages of a frame (the per-pixel kernels in pixel_maps.cpp,
/// the region finding in moving_regions.cpp, the tracking in region_tracker.cpp).
#include "nav4d/perception/perceiver.hpp"

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <deque>
#include <exception>
#include <future>
#include <mutex>
#include <opencv2/video/tracking.hpp>
#include <string>
#include <utility>

#include "nav4d/core/error.hpp"
#include "perception/moving_regions.hpp"
#include "perception/pixel_maps.hpp"
#include "perception/region_tracker.hpp"

namespace nav4d::perception {

struct Perceiver::Impl {
  cv::Ptr<cv::DISOpticalFlow> dis;
  detail::RegionTracker tracker;
};

/// The side job's work (Perceiver::pair_work).
struct Perceiver::PairWork {
  cv::Mat flow, prior, predicted_depth, prev_gradient;
  double rotation_shift_px = 0;
  bool prior_used = false;
  double flow_ms = 0;
};

namespace {

double ms_since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t).count();
}

}  // namespace

stereo::SgmSettings perception_matcher_settings() {
  stereo::SgmSettings s;
  s.num_disparities = 96;
  s.levels = 1;
  s.band = 32;
  s.coarse_paths = 4;  // the coarse level only places the bands: same MH_01 and simulated figures, ~4 % faster
  // The penalties the perception's figures were measured with (the stereo defaults, 16 and 250,
  // gave a worse simulated moving-mask IoU and object velocity: 0.890 and 0.043 m/s).
  s.p1 = 12;
  s.p2 = 300;
  return s;
}

Perceiver::Perceiver(const stereo::StereoCalib& calib, const stereo::SgmSettings& matcher,
                     const PerceptionSettings& settings)
    : calib_(calib),
      matcher_settings_(matcher),
      matcher_(calib, matcher, settings.max_depth_m),
      s_(settings),
      cloud_(settings) {
  s_.validate();
  impl_ =
      std::make_unique<Impl>(Impl{cv::DISOpticalFlow::create(s_.flow_preset), detail::RegionTracker(s_.track_gate_m)});
  cv::DISOpticalFlow& dis = *impl_->dis;
  if (s_.flow_patch_stride > 0) dis.setPatchStride(s_.flow_patch_stride);
  if (s_.flow_descent_iterations > 0) dis.setGradientDescentIterations(s_.flow_descent_iterations);
  if (s_.flow_refinement_iterations >= 0) dis.setVariationalRefinementIterations(s_.flow_refinement_iterations);
  if (!(calib.f > 0) || !(calib.baseline_m > 0))
    throw InvalidArgument("perception needs a calibrated rig (f, baseline > 0)");
}

Perceiver::~Perceiver() {
  try {
    wait_cloud();
  } catch (...) {
    // A failed background insertion has nothing left to report to at destruction.
  }
}

const std::vector<Track>& Perceiver::tracks() const { return impl_->tracker.tracks(); }

void Perceiver::wait_cloud() const {
  if (cloud_job_.valid()) cloud_job_.get();  // rethrows what the insertion threw
}

Perceiver::PairWork Perceiver::pair_work(const cv::Mat& gray, const Eigen::Isometry3d& t_cur_prev) {
  PairWork w;
  const auto t_flow = std::chrono::steady_clock::now();
  // DIS starts from a flow field of the image's size and type when it is given one.
  const Eigen::Matrix3d r_prev_cur = t_cur_prev.linear().transpose();
  w.rotation_shift_px = detail::rotation_shift_px(r_prev_cur, calib_, gray.cols, gray.rows);
  if (s_.flow_rotation_prior && w.rotation_shift_px >= s_.flow_prior_min_px) {
    w.prior = detail::rotation_flow(r_prev_cur, calib_, gray.cols, gray.rows);
    w.flow = w.prior.clone();
    w.prior_used = true;
  }
  impl_->dis->calc(gray, prev_gray_, w.flow);
  w.flow_ms = ms_since(t_flow);
  w.predicted_depth = detail::predict_depth(prev_depth_, t_cur_prev, calib_);
  w.prev_gradient = detail::depth_gradient(prev_depth_);
  return w;
}

void Perceiver::compare_with_previous(FrameResult& r, const PairWork& pair, std::int64_t t_ns,
                                      const Eigen::Isometry3d& t_wc, const Eigen::Vector3d& v_robot) {
  r.has_previous = true;
  r.flow_ms = pair.flow_ms;
  r.rotation_shift_px = pair.rotation_shift_px;
  r.flow_prior_used = pair.prior_used;
  r.predicted_depth = pair.predicted_depth;
  const double dt = static_cast<double>(t_ns - prev_t_ns_) * 1e-9;
  detail::MotionMaps maps = detail::motion_maps(
      {r.depth, prev_depth_, r.predicted_depth, pair.flow, pair.prior, pair.prev_gradient, t_wc, prev_pose_, dt},
      calib_, s_);
  r.residual = std::move(maps.residual);
  r.sensor_flow = std::move(maps.sensor_flow);
  r.unexplained_flow = std::move(maps.unexplained_flow);
  r.significance = std::move(maps.significance);
  r.moving = std::move(maps.moving);
  r.median_abs_residual_m = maps.median_abs_residual_m;
  r.regions = detail::find_moving_regions(r.moving, r.depth, r.unexplained_flow, t_wc, v_robot, calib_, s_);
  impl_->tracker.associate(r.regions, static_cast<double>(t_ns - t0_ns_) * 1e-9);
  r.moving_share =
      maps.with_change ? static_cast<double>(cv::countNonZero(r.moving)) / static_cast<double>(maps.with_change) : 0.0;
}

void Perceiver::insert_cloud(const cv::Mat& left, const cv::Mat& moving, const Eigen::Isometry3d& t_wc, double zeta) {
  // Valid points in the world, stamped with zeta, static and moving apart. Inserted in the
  // background (it overlaps the next frame's matching) from the Perceiver's own copies.
  cloud_job_ = std::async(std::launch::async, [this, moving = moving.clone(),
                                               color = left.channels() == 3 ? left.clone() : cv::Mat(), t_wc, zeta] {
    const std::vector<Cloud4D::Point> points =
        detail::cloud_points(prev_depth_, prev_gray_, color, moving, t_wc, calib_, s_.cloud_stride);
    cloud_.add(points, zeta);
  });
}

void Perceiver::check_order(std::int64_t t_ns) const {
  if (have_prev_ && t_ns <= prev_t_ns_) {
    throw InvalidArgument("perception frames must come in time order: " + std::to_string(t_ns) + " ns after " +
                          std::to_string(prev_t_ns_) + " ns");
  }
}

FrameResult Perceiver::push(std::int64_t t_ns, const cv::Mat& left, const cv::Mat& right, const Eigen::Isometry3d& t_wc,
                            const Eigen::Vector3d& v_robot) {
  const auto t_start = std::chrono::steady_clock::now();
  check_order(t_ns);
  const cv::Mat gray = detail::gray_of(left);
  // What needs only the previous frame and the poses runs on its own thread beside the stereo
  // matcher, which keeps its own threads (neither touches global settings).
  std::future<PairWork> side_job;
  if (have_prev_) {
    side_job =
        std::async(std::launch::async, [this, &gray, t_cur_prev = Eigen::Isometry3d(t_wc.inverse() * prev_pose_)] {
          return pair_work(gray, t_cur_prev);
        });
  }
  MatchedFrame m = matcher_.match(t_ns, left, right);
  m.gray = gray;
  return perceive(std::move(m), std::move(side_job), t_wc, v_robot, t_start);
}

FrameResult Perceiver::push(MatchedFrame frame, const Eigen::Isometry3d& t_wc, const Eigen::Vector3d& v_robot) {
  const auto t_start = std::chrono::steady_clock::now();
  check_order(frame.t_ns);
  if (frame.depth.empty() || frame.gray.size() != frame.depth.size()) {
    throw InvalidArgument("perception of a matched frame at " + std::to_string(frame.t_ns) +
                          " ns: it has no depth or its depth and image differ in size");
  }
  std::future<PairWork> side_job;
  if (have_prev_) {
    // Matched elsewhere already: the flow runs here, on the caller's thread.
    std::promise<PairWork> flow;
    flow.set_value(pair_work(frame.gray, t_wc.inverse() * prev_pose_));
    side_job = flow.get_future();
  }
  return perceive(std::move(frame), std::move(side_job), t_wc, v_robot, t_start);
}

FrameResult Perceiver::perceive(MatchedFrame m, std::future<PairWork> side_job, const Eigen::Isometry3d& t_wc,
                                const Eigen::Vector3d& v_robot, std::chrono::steady_clock::time_point t_start) {
  FrameResult r;
  r.t_ns = m.t_ns;
  r.t_world_cam = t_wc;
  r.robot_velocity_w = v_robot;
  r.stereo_ms = m.stereo_ms;
  r.depth = std::move(m.depth);
  r.valid_share = m.valid_share;
  if (!have_prev_) t0_ns_ = m.t_ns;
  const double zeta = s_.c * static_cast<double>(m.t_ns - t0_ns_) * 1e-9;
  if (have_prev_) {
    compare_with_previous(r, side_job.get(), m.t_ns, t_wc, v_robot);
  } else {
    r.moving = cv::Mat::zeros(r.depth.rows, r.depth.cols, CV_8U);
  }
  // The previous frame's cloud insertion reads prev_gray_ and prev_depth_: done before they change.
  wait_cloud();
  prev_gray_ = m.gray.clone();
  prev_depth_ = r.depth.clone();
  prev_pose_ = t_wc;
  prev_t_ns_ = m.t_ns;
  have_prev_ = true;
  insert_cloud(m.left, r.moving, t_wc, zeta);
  r.total_ms = ms_since(t_start);
  return r;
}

FrameMatcher::FrameMatcher(const stereo::StereoCalib& calib, const stereo::SgmSettings& matcher, double max_depth_m)
    : calib_(calib), matcher_(matcher), max_depth_m_(max_depth_m) {}

MatchedFrame FrameMatcher::match(std::int64_t t_ns, const cv::Mat& left, const cv::Mat& right) {
  MatchedFrame m;
  m.t_ns = t_ns;
  m.left = left;
  m.gray = detail::gray_of(left);
  const auto st = matcher_.match(left, right);
  m.stereo_ms = st.compute_ms;
  m.depth = stereo::depth_from_disparity(st.disparity, calib_);
  m.valid_share = detail::limit_depth(m.depth, max_depth_m_);  // beyond the largest depth: invalid
  return m;
}

/// The queue between the matching thread and the caller.
struct MatchAhead::State {
  State(FrameMatcher m_, Source s_, std::size_t c_) : matcher(std::move(m_)), source(std::move(s_)), capacity(c_) {}
  FrameMatcher matcher;
  Source source;
  std::size_t capacity;
  std::mutex m;
  std::condition_variable changed;
  std::deque<Item> ready;
  bool done = false;  ///< the source has no more pairs (or the thread failed)
  bool stop = false;  ///< the caller has gone
  std::exception_ptr error;

  void run() {
    try {
      for (;;) {
        {
          std::unique_lock<std::mutex> lock(m);
          changed.wait(lock, [&] { return stop || ready.size() < capacity; });
          if (stop) return;
        }
        std::optional<stereo::PairReader::Pair> pair = source();
        if (!pair) break;
        Item item;
        item.t_ns = pair->t_ns;
        item.unreadable = std::move(pair->unreadable);
        item.problem = std::move(pair->problem);
        if (item.unreadable.empty())
          item.frame = matcher.match(pair->t_ns, pair->rectified.left, pair->rectified.right);
        const std::lock_guard<std::mutex> lock(m);
        ready.push_back(std::move(item));
        changed.notify_all();
      }
    } catch (...) {
      const std::lock_guard<std::mutex> lock(m);
      error = std::current_exception();
    }
    const std::lock_guard<std::mutex> lock(m);
    done = true;
    changed.notify_all();
  }
};

MatchAhead::MatchAhead(FrameMatcher matcher, Source source, std::size_t capacity)
    : state_(std::make_unique<State>(std::move(matcher), std::move(source), std::max<std::size_t>(capacity, 1))) {
  thread_ = std::thread([s = state_.get()] { s->run(); });
}

MatchAhead::~MatchAhead() {
  {
    const std::lock_guard<std::mutex> lock(state_->m);
    state_->stop = true;
  }
  state_->changed.notify_all();
  thread_.join();
}

std::optional<MatchAhead::Item> MatchAhead::next() {
  std::unique_lock<std::mutex> lock(state_->m);
  state_->changed.wait(lock, [&] { return !state_->ready.empty() || state_->done; });
  if (state_->ready.empty()) {
    if (state_->error) std::rethrow_exception(state_->error);
    return std::nullopt;
  }
  Item item = std::move(state_->ready.front());
  state_->ready.pop_front();
  state_->changed.notify_all();
  return item;
}

}  // namespace nav4d::perception
