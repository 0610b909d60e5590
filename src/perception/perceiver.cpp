/// @file
/// @brief Perception over time.
#include "nav4d/perception/perceiver.hpp"

#include "nav4d/core/statistics.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstring>
#include <future>
#include <limits>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>
#include <optional>
#include <sstream>

#include "nav4d/core/atomic_file.hpp"
#include "nav4d/core/error.hpp"
#include "nav4d/core/format.hpp"
#include "nav4d/spacetime/lorentz.hpp"

namespace nav4d::perception {
namespace {

/// Per pixel, the larger of the depth map's central differences along x and y (m per pixel);
/// one-sided next to an invalid neighbour, 0 where both neighbours along an axis are invalid.
cv::Mat depth_gradient(const cv::Mat& depth) {
  cv::Mat g(depth.size(), CV_32F, cv::Scalar(0.0f));
  const int w = depth.cols, h = depth.rows;
  const auto diff = [](float a, float here, float b) {
    const bool fa = std::isfinite(a), fb = std::isfinite(b);
    if (fa && fb) return 0.5f * std::abs(b - a);
    if (fa) return std::abs(here - a);
    if (fb) return std::abs(b - here);
    return 0.0f;
  };
  cv::parallel_for_(cv::Range(0, h), [&](const cv::Range& rows) {
    const float inf = std::numeric_limits<float>::infinity();
    for (int v = rows.start; v < rows.end; ++v) {
      const float* d = depth.ptr<float>(v);
      const float* up = v > 0 ? depth.ptr<float>(v - 1) : nullptr;
      const float* dn = v + 1 < h ? depth.ptr<float>(v + 1) : nullptr;
      float* out = g.ptr<float>(v);
      for (int u = 0; u < w; ++u) {
        if (!std::isfinite(d[u])) continue;
        const float gx = diff(u > 0 ? d[u - 1] : inf, d[u], u + 1 < w ? d[u + 1] : inf);
        const float gy = diff(up ? up[u] : inf, d[u], dn ? dn[u] : inf);
        out[u] = std::max(gx, gy);
      }
    }
  });
  return g;
}

constexpr float kInf = std::numeric_limits<float>::infinity();

/// The rectified left camera's back-projection: the 3-D point of pixel (u, v) at depth z (the
/// focal length's reciprocal kept: the per-pixel loops make two per pixel).
struct BackProjector {
  explicit BackProjector(const stereo::StereoCalib& c) : inv_f(1.0 / c.f), cx(c.cx0), cy(c.cy) {}
  [[nodiscard]] Eigen::Vector3d operator()(double u, double v, double z) const {
    const double s = z * inv_f;
    return {(u - cx) * s, (v - cy) * s, z};
  }
  double inv_f, cx, cy;
};

/// std::lround for pixel coordinates, inlined (lround is a library call, and the per-pixel loops
/// make two per pixel): the same integer for x > -0.5; -1 (off the image, as any negative) at or
/// below it and for NaN.
inline int pixel_round(double x) {
  if (!(x > -0.5)) return -1;
  if (x >= 2e9) return std::numeric_limits<int>::max();
  return static_cast<int>(x + 0.5);
}

/// The dynamic depth map's prediction: the previous depth moved by the ego-motion t_cur_prev
/// (previous camera in the current one), z-buffer splat to the nearest pixel (CV_32F, inf none).
cv::Mat predict_depth(const cv::Mat& prev_depth, const Eigen::Isometry3d& t_cur_prev, const stereo::StereoCalib& c) {
  const int W = prev_depth.cols, H = prev_depth.rows;
  cv::Mat out(H, W, CV_32F, cv::Scalar(kInf));
  const BackProjector camera_point(c);
  for (int v = 0; v < H; ++v) {
    const float* zp = prev_depth.ptr<float>(v);
    for (int u = 0; u < W; ++u) {
      if (!std::isfinite(zp[u])) continue;
      const Eigen::Vector3d q = t_cur_prev * camera_point(u, v, zp[u]);
      if (q.z() <= 0.05) continue;
      const double fz = c.f / q.z();
      const int uu = pixel_round(q.x() * fz + c.cx0);
      const int vv = pixel_round(q.y() * fz + c.cy);
      if (uu < 0 || vv < 0 || uu >= W || vv >= H) continue;
      float& dst = out.at<float>(vv, uu);
      dst = std::min(dst, static_cast<float>(q.z()));
    }
  }
  return out;
}

/// Where the previous camera sees the ray `d_prev` (its frame) of current pixel (u, v): the
/// pixel's image motion; nullopt behind that camera.
std::optional<cv::Vec2f> rotated_motion(const Eigen::Vector3d& d_prev, const stereo::StereoCalib& c, double u,
                                        double v) {
  if (d_prev.z() <= 1e-6) return std::nullopt;
  const double fz = c.f / d_prev.z();
  return cv::Vec2f(static_cast<float>(d_prev.x() * fz + c.cx0 - u), static_cast<float>(d_prev.y() * fz + c.cy - v));
}

/// The image motion (current -> previous pixel, CV_32FC2) of the rotation alone between the two
/// camera frames: pixel x of the current view sees the ray K^-1 x, which the previous camera
/// sees as R_prev_cur K^-1 x. Translation would need the depth; at camera rates it is small.
cv::Mat rotation_flow(const Eigen::Matrix3d& r_prev_cur, const stereo::StereoCalib& c, int w, int h) {
  // One thread (it runs on the flow's side thread beside the matcher, about 1 ms per frame): a
  // parallel loop here woke OpenCV's pool and cost more CPU time than it saved.
  cv::Mat flow(h, w, CV_32FC2);
  const double inv_f = 1.0 / c.f;
  const Eigen::Vector3d step = r_prev_cur.col(0) * inv_f;  // one pixel to the right
  for (int v = 0; v < h; ++v) {
    auto* out = flow.ptr<cv::Vec2f>(v);
    const Eigen::Vector3d row = r_prev_cur * Eigen::Vector3d(-c.cx0 * inv_f, (v - c.cy) * inv_f, 1.0);
    for (int u = 0; u < w; ++u) {
      // Behind the previous camera: no prior.
      out[u] = rotated_motion(row + step * u, c, u, v).value_or(cv::Vec2f(0.0f, 0.0f));
    }
  }
  return flow;
}

/// The largest image motion of the rotation alone over the image's corners and centre, px.
double rotation_shift_px(const Eigen::Matrix3d& r_prev_cur, const stereo::StereoCalib& c, int w, int h) {
  double most = 0.0;
  for (const auto& [u, v] : {std::pair{0.0, 0.0}, {w - 1.0, 0.0}, {0.0, h - 1.0}, {w - 1.0, h - 1.0}, {c.cx0, c.cy}}) {
    const auto m = rotated_motion(r_prev_cur * Eigen::Vector3d((u - c.cx0) / c.f, (v - c.cy) / c.f, 1.0), c, u, v);
    if (!m) return std::numeric_limits<double>::infinity();  // turned by 90 degrees or more
    most = std::max(most, std::hypot(static_cast<double>((*m)[0]), static_cast<double>((*m)[1])));
  }
  return most;
}

cv::Mat gray_of(const cv::Mat& img) {
  if (img.channels() == 1) return img;
  cv::Mat g;
  cv::cvtColor(img, g, img.channels() == 4 ? cv::COLOR_BGRA2GRAY : cv::COLOR_BGR2GRAY);
  return g;
}

/// The upper median (0 for an empty set), reordering `v`.
template <class T>
double median_of(std::vector<T>& v) {
  return upper_median_inplace(v).value_or(0.0);
}

}  // namespace

void PerceptionSettings::validate() const {
  if (!(c > 0)) throw InvalidArgument("perception: c must be > 0");
  if (!(sigma_disparity_px > 0) || !(sigma_flow_px >= 0) || !(k_sigma > 0) || !(min_motion_m >= 0)) {
    throw InvalidArgument("perception: noise levels and thresholds must be positive");
  }
  if (!(voxel_m > 0) || !(zeta_bin_m > 0) || max_voxels == 0 || cloud_stride < 1) {
    throw InvalidArgument("perception: voxel_m, zeta_bin_m must be > 0, max_voxels and cloud_stride >= 1");
  }
  if (!(min_region_share >= 0 && min_region_share < 1))
    throw InvalidArgument("perception: min_region_share must be in [0, 1)");
  if (!(max_object_speed_mps > 0)) throw InvalidArgument("perception: max_object_speed_mps must be > 0");
  if (!(flow_prior_min_px >= 0)) {
    throw InvalidArgument("perception: flow_prior_min_px " + fmt_num(flow_prior_min_px) + " must be >= 0");
  }
  if (!(region_depth_window > 0 && region_depth_window <= 1)) {
    throw InvalidArgument("perception: region_depth_window " + fmt_num(region_depth_window) + " must be in (0, 1]");
  }
  if (flow_preset != cv::DISOpticalFlow::PRESET_ULTRAFAST && flow_preset != cv::DISOpticalFlow::PRESET_FAST &&
      flow_preset != cv::DISOpticalFlow::PRESET_MEDIUM) {
    throw InvalidArgument("perception: flow_preset " + std::to_string(flow_preset) +
                          " must be a cv::DISOpticalFlow preset (ULTRAFAST 0, FAST 1, MEDIUM 2)");
  }
  // The presets' patches are 8 px: a stride beyond it would leave pixels without a patch.
  if (flow_patch_stride == 0 || flow_patch_stride > 8) {
    throw InvalidArgument("perception: flow_patch_stride " + std::to_string(flow_patch_stride) +
                          " must be in [1, 8] (or negative: the preset's)");
  }
  if (flow_descent_iterations == 0) {
    throw InvalidArgument("perception: flow_descent_iterations must be >= 1 (or negative: the preset's)");
  }
}

struct Perceiver::Flow {
  cv::Ptr<cv::DISOpticalFlow> dis;
};

// PerceptionSettings spells the presets as OpenCV's numbers without its header.
static_assert(cv::DISOpticalFlow::PRESET_ULTRAFAST == 0 && cv::DISOpticalFlow::PRESET_FAST == 1 &&
              cv::DISOpticalFlow::PRESET_MEDIUM == 2);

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
    : calib_(calib), matcher_(matcher), s_(settings), cloud_(settings) {
  s_.validate();
  flow_ = std::make_unique<Flow>();
  flow_->dis = cv::DISOpticalFlow::create(s_.flow_preset);
  if (s_.flow_patch_stride > 0) flow_->dis->setPatchStride(s_.flow_patch_stride);
  if (s_.flow_descent_iterations > 0) flow_->dis->setGradientDescentIterations(s_.flow_descent_iterations);
  if (s_.flow_refinement_iterations >= 0) {
    flow_->dis->setVariationalRefinementIterations(s_.flow_refinement_iterations);
  }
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

void Perceiver::wait_cloud() const {
  if (cloud_job_.valid()) cloud_job_.get();  // rethrows what the insertion threw
}

void Perceiver::find_regions(FrameResult& r, std::int64_t t_ns, const Eigen::Isometry3d& t_wc,
                             const Eigen::Vector3d& v_robot) {
  const int W = r.depth.cols, H = r.depth.rows;
  const BackProjector backproject(calib_);
  cv::morphologyEx(r.moving, r.moving, cv::MORPH_OPEN, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(3, 3)));
  cv::Mat labels, stats, cents;
  const int n = cv::connectedComponentsWithStats(r.moving, labels, stats, cents, 8, CV_32S);
  const auto min_px = static_cast<int>(s_.min_region_share * W * H);
  cv::Mat kept = cv::Mat::zeros(H, W, CV_8U);
  const double t_rel = static_cast<double>(t_ns - t0_ns_) * 1e-9;
  std::vector<bool> used(tracks_.size(), false);
  for (int l = 1; l < n; ++l) {
    if (stats.at<int>(l, cv::CC_STAT_AREA) < std::max(1, min_px)) continue;
    Region reg;
    reg.bbox = cv::Rect(stats.at<int>(l, cv::CC_STAT_LEFT), stats.at<int>(l, cv::CC_STAT_TOP),
                        stats.at<int>(l, cv::CC_STAT_WIDTH), stats.at<int>(l, cv::CC_STAT_HEIGHT));
    struct RegionPoint {
      Eigen::Vector3d p_w;
      float z;         // depth in the camera
      cv::Vec3f flow;  // unexplained change, m/s (NaN: none)
    };
    std::vector<RegionPoint> pts;
    for (int v = reg.bbox.y; v < reg.bbox.y + reg.bbox.height; ++v) {
      for (int u = reg.bbox.x; u < reg.bbox.x + reg.bbox.width; ++u) {
        if (labels.at<int>(v, u) != l) continue;
        kept.at<std::uint8_t>(v, u) = 255;
        // The opening's dilation can add pixels without depth: in the mask, not in the
        // region's points (an infinite point would poison the medians and the radius).
        const float z = r.depth.at<float>(v, u);
        if (!std::isfinite(z)) continue;
        pts.push_back({t_wc * backproject(u, v, z), z, r.unexplained_flow.at<cv::Vec3f>(v, u)});
      }
    }
    reg.pixels = pts.size();
    if (pts.empty()) continue;  // no pixel of it has a depth: nothing to place
    // The object is the region's points near its median depth: a moving object's mask also
    // holds background it has just uncovered (whose depth changed by its passing), metres
    // behind it, which would inflate the radius (4.5 m for a sphere of 0.45 m in the default
    // run) and bend the centroid. The velocity stays the median over the whole region.
    std::vector<float> zs;
    for (const auto& q : pts) zs.push_back(q.z);
    const double z_med = median_of(zs);
    const double window = s_.region_depth_window * z_med;
    std::vector<double> px, py, pz, vx, vy, vz;
    for (const auto& q : pts) {
      if (std::isfinite(q.flow[0])) {
        vx.push_back(q.flow[0]);
        vy.push_back(q.flow[1]);
        vz.push_back(q.flow[2]);
      }
      if (std::abs(static_cast<double>(q.z) - z_med) > window) continue;
      px.push_back(q.p_w.x());
      py.push_back(q.p_w.y());
      pz.push_back(q.p_w.z());
    }
    reg.object_pixels = px.size();
    std::vector<double> cxs = px, cys = py, czs = pz;
    reg.centroid_w = Eigen::Vector3d(median_of(cxs), median_of(cys), median_of(czs));
    reg.velocity_w = Eigen::Vector3d(median_of(vx), median_of(vy), median_of(vz));
    std::vector<double> rad;
    for (std::size_t i = 0; i < px.size(); ++i)
      rad.push_back(std::hypot(px[i] - reg.centroid_w.x(), py[i] - reg.centroid_w.y()));
    std::sort(rad.begin(), rad.end());
    reg.radius_m = rad.empty() ? 0.0 : rad[static_cast<std::size_t>(0.9 * static_cast<double>(rad.size() - 1))];
    reg.relative_plain = reg.velocity_w - v_robot;
    try {
      reg.relative_lorentz = spacetime::relative_velocity(reg.velocity_w, v_robot, s_.c);
    } catch (const SuperluminalError&) {
      // v >= c: the transformation is undefined; say so instead of a number.
      reg.relative_lorentz = Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
      reg.superluminal = true;
    }
    // Tracking: the nearest prediction within the gate.
    int best = -1;
    double best_d = s_.track_gate_m;
    for (std::size_t k = 0; k < tracks_.size(); ++k) {
      if (used[k]) continue;
      const auto& w = tracks_[k].waypoints.back();
      const Eigen::Vector3d pred = w.tail<3>() + tracks_[k].last_velocity * (t_rel - w(0));
      const double d = (pred - reg.centroid_w).norm();
      if (d < best_d) {
        best_d = d;
        best = static_cast<int>(k);
      }
    }
    if (best < 0) {
      tracks_.push_back(Track{static_cast<int>(tracks_.size()), 0.0, {}, Eigen::Vector3d::Zero()});
      used.push_back(false);
      best = static_cast<int>(tracks_.size() - 1);
    }
    used[static_cast<std::size_t>(best)] = true;
    Track& tr = tracks_[static_cast<std::size_t>(best)];
    tr.waypoints.emplace_back(t_rel, reg.centroid_w.x(), reg.centroid_w.y(), reg.centroid_w.z());
    tr.last_velocity = reg.velocity_w;
    tr.radius_m = std::max(tr.radius_m, reg.radius_m);
    reg.track = tr.id;
    r.regions.push_back(reg);
  }
  r.moving = kept;
}

FrameResult Perceiver::push(std::int64_t t_ns, const cv::Mat& left, const cv::Mat& right, const Eigen::Isometry3d& t_wc,
                            const Eigen::Vector3d& v_robot) {
  const auto t_start = std::chrono::steady_clock::now();
  if (have_prev_ && t_ns <= prev_t_ns_) {
    throw InvalidArgument("perception frames must come in time order: " + std::to_string(t_ns) + " ns after " +
                          std::to_string(prev_t_ns_) + " ns");
  }
  FrameResult r;
  r.t_ns = t_ns;
  r.t_world_cam = t_wc;
  r.robot_velocity_w = v_robot;
  const cv::Mat gray = gray_of(left);
  // What needs only the previous frame and the poses runs on its own thread beside the stereo
  // matcher, which keeps its own threads (neither touches global settings): the optical flow
  // (current -> previous, the two gray images), the predicted depth and the previous depth's
  // gradient. The matcher's thread writes other members of r.
  cv::Mat flow, grad, prior;
  std::future<double> side_job;
  if (have_prev_) {
    side_job = std::async(std::launch::async, [&, t_cur_prev = Eigen::Isometry3d(t_wc.inverse() * prev_pose_)] {
      const auto t_flow = std::chrono::steady_clock::now();
      // DIS starts from a flow field of the image's size and type when it is given one.
      const Eigen::Matrix3d r_prev_cur = t_cur_prev.linear().transpose();
      r.rotation_shift_px = rotation_shift_px(r_prev_cur, calib_, gray.cols, gray.rows);
      if (s_.flow_rotation_prior && r.rotation_shift_px >= s_.flow_prior_min_px) {
        prior = rotation_flow(r_prev_cur, calib_, gray.cols, gray.rows);
        flow = prior.clone();
        r.flow_prior_used = true;
      }
      flow_->dis->calc(gray, prev_gray_, flow);
      const double flow_ms =
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t_flow).count();
      r.predicted_depth = predict_depth(prev_depth_, t_cur_prev, calib_);
      grad = depth_gradient(prev_depth_);
      return flow_ms;
    });
  }
  const auto st = matcher_.match(left, right);
  r.stereo_ms = st.compute_ms;
  r.depth = stereo::depth_from_disparity(st.disparity, calib_);
  const int W = r.depth.cols, H = r.depth.rows;
  {
    // Beyond the largest depth: invalid; the valid share counted in the same pass.
    const auto max_depth = static_cast<float>(s_.max_depth_m);
    std::atomic<std::size_t> valid{0};
    cv::parallel_for_(cv::Range(0, H), [&](const cv::Range& rows) {
      std::size_t n = 0;
      for (int v = rows.start; v < rows.end; ++v) {
        float* z = r.depth.ptr<float>(v);
        for (int u = 0; u < W; ++u) {
          if (z[u] > max_depth) z[u] = kInf;
          n += z[u] != kInf ? 1U : 0U;
        }
      }
      valid += n;
    });
    r.valid_share = static_cast<double>(valid.load()) / static_cast<double>(W * H);
  }
  const double f = calib_.f;
  const BackProjector backproject(calib_);
  if (!have_prev_) t0_ns_ = t_ns;
  const double zeta = s_.c * static_cast<double>(t_ns - t0_ns_) * 1e-9;
  r.moving = cv::Mat::zeros(H, W, CV_8U);
  if (have_prev_) {
    r.has_previous = true;
    const double dt = static_cast<double>(t_ns - prev_t_ns_) * 1e-9;
    r.flow_ms = side_job.get();  // also the predicted depth and grad
    // The dynamic depth residual (where both depths exist) is computed in the per-pixel pass
    // below; each row keeps its absolute residuals from entry v * W of abs_res on (float: the
    // residuals are float, and the selection is twice as fast).
    r.residual = cv::Mat(H, W, CV_32F, cv::Scalar(std::numeric_limits<float>::quiet_NaN()));
    std::vector<float> abs_res(static_cast<std::size_t>(W) * static_cast<std::size_t>(H));
    std::vector<std::size_t> abs_res_count(static_cast<std::size_t>(H), 0);
    // Correspondences from dense optical flow (current -> previous), then 3-D positional change.
    r.sensor_flow = cv::Mat(H, W, CV_32FC3, cv::Scalar::all(std::numeric_limits<float>::quiet_NaN()));
    r.unexplained_flow = r.sensor_flow.clone();
    r.significance = cv::Mat(H, W, CV_32F, cv::Scalar(std::numeric_limits<float>::quiet_NaN()));
    const double sigma_over_fb = s_.sigma_disparity_px / (f * calib_.baseline_m);
    const Eigen::Matrix3d r_cur = t_wc.linear(), r_prev = prev_pose_.linear();
    const Eigen::Vector3d shift_w = t_wc.translation() - prev_pose_.translation();  // camera displacement
    // The previous depth is read where the flow lands (rounded to a pixel): a correspondence off
    // by sigma_c pixels reads a depth off by the local depth gradient times sigma_c, which at
    // depth edges and grazing surfaces far exceeds the stereo noise.
    // (grad: from the side job.)
    const double sigma_c2 = s_.sigma_flow_px * s_.sigma_flow_px + 1.0 / 12.0;
    const double inv_dt = 1.0 / dt;
    const double max_speed2 = s_.max_object_speed_mps * s_.max_object_speed_mps;
    const double lat2 = 2.0 * s_.sigma_flow_px * s_.sigma_flow_px / (f * f);  // s_lat^2 / z^2 (flow of both frames)
    const double k2 = s_.k_sigma * s_.k_sigma;
    const double min_motion2 = s_.min_motion_m * s_.min_motion_m;
    // Rows in parallel: every pixel writes only its own entries.
    std::atomic<std::size_t> with_change{0};
    cv::parallel_for_(cv::Range(0, H), [&](const cv::Range& rows) {
      std::size_t changed = 0;
      for (int v = rows.start; v < rows.end; ++v) {
        {
          const float* zc = r.depth.ptr<float>(v);
          const float* zq = r.predicted_depth.ptr<float>(v);
          float* res = r.residual.ptr<float>(v);
          float* ar = abs_res.data() + static_cast<std::size_t>(v) * static_cast<std::size_t>(W);
          std::size_t n = 0;
          for (int u = 0; u < W; ++u) {
            if (zc[u] == kInf || zq[u] == kInf) continue;
            res[u] = zc[u] - zq[u];
            ar[n++] = std::abs(res[u]);
          }
          abs_res_count[static_cast<std::size_t>(v)] = n;
        }
        for (int u = 0; u < W; ++u) {
          const float z = r.depth.at<float>(v, u);
          if (!std::isfinite(z)) continue;
          if (!prior.empty()) {
            // Content the turn brought into view has no counterpart in the previous image,
            // whatever the flow found for it.
            const cv::Vec2f pr = prior.at<cv::Vec2f>(v, u);
            const float pu = static_cast<float>(u) + pr[0], pv = static_cast<float>(v) + pr[1];
            if (!(pu >= 0.0f && pv >= 0.0f && pu <= static_cast<float>(W - 1) && pv <= static_cast<float>(H - 1)))
              continue;
          }
          const cv::Vec2f fl = flow.at<cv::Vec2f>(v, u);
          const double up = u + static_cast<double>(fl[0]), vp = v + static_cast<double>(fl[1]);
          const int iu = pixel_round(up), iv = pixel_round(vp);
          if (iu < 0 || iv < 0 || iu >= W || iv >= H) continue;
          const float zp = prev_depth_.at<float>(iv, iu);
          if (!std::isfinite(zp)) continue;
          const Eigen::Vector3d pc = backproject(u, v, z), pp = backproject(up, vp, zp);
          const Eigen::Vector3d rel = (pc - pp) * inv_dt;         // relative to the sensor
          const Eigen::Vector3d rpc = r_cur * pc;                 // the viewing ray in the world, |pc| long
          const Eigen::Vector3d d = rpc + shift_w - r_prev * pp;  // ego-motion removed, per frame
          const Eigen::Vector3d world = d * inv_dt;
          if (world.squaredNorm() > max_speed2) continue;  // a correspondence failure, not a motion
          r.sensor_flow.at<cv::Vec3f>(v, u) =
              cv::Vec3f(static_cast<float>(rel.x()), static_cast<float>(rel.y()), static_cast<float>(rel.z()));
          r.unexplained_flow.at<cv::Vec3f>(v, u) =
              cv::Vec3f(static_cast<float>(world.x()), static_cast<float>(world.y()), static_cast<float>(world.z()));
          ++changed;
          // Uncertainty of the displacement, anisotropic: along the viewing ray two stereo depths
          // (sigma grows with z^2) and the previous depth's change over the correspondence's
          // error, across it the optical flow (grows with z).
          // (Squared throughout: one square root per pixel, for the significance.)
          const double zd = static_cast<double>(z);
          const double s_stereo = zd * zd * sigma_over_fb;
          const double g = static_cast<double>(grad.at<float>(iv, iu));
          const double s_ray2 = 2.0 * s_stereo * s_stereo + g * g * sigma_c2;
          const double s_lat2 = lat2 * zd * zd;
          const double d2 = d.squaredNorm();
          // Along the viewing ray and across it (squared: no root).
          const double d_dot_ray = d.dot(rpc);
          const double d_ray2 = d_dot_ray * d_dot_ray / pc.squaredNorm();
          const double d_lat2 = std::max(0.0, d2 - d_ray2);
          const double m2 = (d_ray2 * s_lat2 + d_lat2 * s_ray2) / (s_ray2 * s_lat2);
          r.significance.at<float>(v, u) = static_cast<float>(std::sqrt(m2));
          if (m2 > k2 && d2 > min_motion2) {
            r.moving.at<std::uint8_t>(v, u) = 255;
          }
        }
      }
      with_change += changed;
    });
    {
      // The rows' residuals side by side (row v's start never precedes the entries kept so far).
      std::size_t n = 0;
      for (int v = 0; v < H; ++v) {
        const std::size_t from = static_cast<std::size_t>(v) * static_cast<std::size_t>(W);
        const std::size_t k = abs_res_count[static_cast<std::size_t>(v)];
        if (from != n) std::memmove(abs_res.data() + n, abs_res.data() + from, k * sizeof(float));
        n += k;
      }
      abs_res.resize(n);
      r.median_abs_residual_m = median_of(abs_res);
    }
    find_regions(r, t_ns, t_wc, v_robot);
    const std::size_t changed_total = with_change.load();
    r.moving_share =
        changed_total ? static_cast<double>(cv::countNonZero(r.moving)) / static_cast<double>(changed_total) : 0.0;
  }
  // The previous frame's cloud insertion reads prev_gray_ and prev_depth_: done before they change.
  wait_cloud();
  prev_gray_ = gray.clone();
  prev_depth_ = r.depth.clone();
  prev_pose_ = t_wc;
  prev_t_ns_ = t_ns;
  have_prev_ = true;
  // The 4D cloud: valid points in the world, stamped with zeta, static and moving apart. Inserted
  // in the background (it overlaps the next frame's matching) from the Perceiver's own copies.
  cloud_job_ = std::async(
      std::launch::async,
      [this, moving = r.moving.clone(), color = left.channels() == 3 ? left.clone() : cv::Mat(), t_wc, zeta, W, H] {
        const cv::Mat& depth = prev_depth_;
        const BackProjector camera_point(calib_);
        std::vector<Cloud4D::Point> points;
        points.reserve(static_cast<std::size_t>(W / s_.cloud_stride + 1) *
                       static_cast<std::size_t>(H / s_.cloud_stride + 1));
        for (int v = 0; v < H; v += s_.cloud_stride) {
          for (int u = 0; u < W; u += s_.cloud_stride) {
            const double z = static_cast<double>(depth.at<float>(v, u));
            if (!std::isfinite(z)) continue;
            const cv::Vec3b bgr =
                color.empty() ? cv::Vec3b::all(prev_gray_.at<std::uint8_t>(v, u)) : color.at<cv::Vec3b>(v, u);
            points.push_back({t_wc * camera_point(u, v, z), bgr, moving.at<std::uint8_t>(v, u) != 0});
          }
        }
        cloud_.add(points, zeta);
      });
  r.total_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t_start).count();
  return r;
}

}  // namespace nav4d::perception
