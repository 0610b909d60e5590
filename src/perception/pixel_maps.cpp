/// @file
/// @brief The per-pixel kernels of perception over time.
#include "perception/pixel_maps.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <utility>

#include "nav4d/core/statistics.hpp"

namespace nav4d::perception::detail {
namespace {

/// Where the previous camera sees the ray `d_prev` (its frame) of current pixel (u, v): the
/// pixel's image motion; nullopt behind that camera.
std::optional<cv::Vec2f> rotated_motion(const Eigen::Vector3d& d_prev, const stereo::StereoCalib& c, double u,
                                        double v) {
  if (d_prev.z() <= 1e-6) return std::nullopt;
  const double fz = c.f / d_prev.z();
  return cv::Vec2f(static_cast<float>(d_prev.x() * fz + c.cx0 - u), static_cast<float>(d_prev.y() * fz + c.cy - v));
}

/// The absolute dynamic depth residuals of the rows, each row's from entry v * W on (float: the
/// residuals are float, and the selection is twice as fast), and their median.
class AbsResiduals {
 public:
  AbsResiduals(int w, int h)
      : w_(static_cast<std::size_t>(w)),
        values_(w_ * static_cast<std::size_t>(h)),
        count_(static_cast<std::size_t>(h), 0) {}
  /// Row v's residual depth - predicted where both exist (into `res`), its absolute values kept.
  void row(int v, const float* zc, const float* zq, float* res) {
    float* ar = values_.data() + static_cast<std::size_t>(v) * w_;
    std::size_t n = 0;
    for (std::size_t u = 0; u < w_; ++u) {
      if (zc[u] == kInf || zq[u] == kInf) continue;
      res[u] = zc[u] - zq[u];
      ar[n++] = std::abs(res[u]);
    }
    count_[static_cast<std::size_t>(v)] = n;
  }
  /// The upper median of all rows' values (0 for none), reordering them.
  double median() {
    // The rows' residuals side by side (row v's start never precedes the entries kept so far).
    std::size_t n = 0;
    for (std::size_t v = 0; v < count_.size(); ++v) {
      const std::size_t from = v * w_;
      const std::size_t k = count_[v];
      if (from != n) std::memmove(values_.data() + n, values_.data() + from, k * sizeof(float));
      n += k;
    }
    values_.resize(n);
    return upper_median_inplace(values_).value_or(0.0);
  }

 private:
  std::size_t w_;
  std::vector<float> values_;
  std::vector<std::size_t> count_;
};

/// The positional change of one pixel's scene point between the frames and its significance
/// under the stereo and optical-flow noise (the constants of a frame pair kept).
class SceneChange {
 public:
  SceneChange(const FramePair& in, const stereo::StereoCalib& c, const PerceptionSettings& s)
      : in_(in),
        backproject_(c),
        w_(in.depth.cols),
        h_(in.depth.rows),
        sigma_over_fb_(s.sigma_disparity_px / (c.f * c.baseline_m)),
        r_cur_(in.t_world_cam.linear()),
        r_prev_(in.prev_t_world_cam.linear()),
        shift_w_(in.t_world_cam.translation() - in.prev_t_world_cam.translation()),
        // The previous depth is read where the flow lands (rounded to a pixel): a correspondence
        // off by sigma_c pixels reads a depth off by the local depth gradient times sigma_c, which
        // at depth edges and grazing surfaces far exceeds the stereo noise.
        sigma_c2_(s.sigma_flow_px * s.sigma_flow_px + 1.0 / 12.0),
        inv_dt_(1.0 / in.dt_s),
        max_speed2_(s.max_object_speed_mps * s.max_object_speed_mps),
        lat2_(2.0 * s.sigma_flow_px * s.sigma_flow_px / (c.f * c.f)),  // s_lat^2 / z^2 (flow of both frames)
        k2_(s.k_sigma * s.k_sigma),
        min_motion2_(s.min_motion_m * s.min_motion_m) {}

  /// Pixel (u, v) with depth z: its sensor-map and unexplained change, significance and moving
  /// flag written to `out`; false (nothing written) without a correspondence or beyond the
  /// largest object speed.
  bool pixel(int u, int v, float z, MotionMaps& out) const {
    const auto m = correspondence(u, v);
    if (!m) return false;
    const Eigen::Vector3d pc = backproject_(u, v, z), pp = backproject_(m->up, m->vp, m->zp);
    const Eigen::Vector3d rel = (pc - pp) * inv_dt_;          // relative to the sensor
    const Eigen::Vector3d rpc = r_cur_ * pc;                  // the viewing ray in the world, |pc| long
    const Eigen::Vector3d d = rpc + shift_w_ - r_prev_ * pp;  // ego-motion removed, per frame
    const Eigen::Vector3d world = d * inv_dt_;
    if (world.squaredNorm() > max_speed2_) return false;  // a correspondence failure, not a motion
    out.sensor_flow.at<cv::Vec3f>(v, u) =
        cv::Vec3f(static_cast<float>(rel.x()), static_cast<float>(rel.y()), static_cast<float>(rel.z()));
    out.unexplained_flow.at<cv::Vec3f>(v, u) =
        cv::Vec3f(static_cast<float>(world.x()), static_cast<float>(world.y()), static_cast<float>(world.z()));
    const double g = static_cast<double>(in_.prev_gradient.at<float>(m->iv, m->iu));
    const double m2 = significance2(d, rpc, pc, static_cast<double>(z), g);
    out.significance.at<float>(v, u) = static_cast<float>(std::sqrt(m2));
    if (m2 > k2_ && d.squaredNorm() > min_motion2_) out.moving.at<std::uint8_t>(v, u) = 255;
    return true;
  }

 private:
  struct Match {
    double up, vp;  ///< the previous pixel, subpixel
    int iu, iv;     ///< rounded
    float zp;       ///< the previous depth there
  };

  /// The previous frame's pixel of (u, v) by the optical flow, with a depth; none where the turn
  /// brought the content into view, the flow leaves the image or the previous depth is missing.
  [[nodiscard]] std::optional<Match> correspondence(int u, int v) const {
    if (!in_.prior.empty()) {
      // Content the turn brought into view has no counterpart in the previous image, whatever
      // the flow found for it.
      const cv::Vec2f pr = in_.prior.at<cv::Vec2f>(v, u);
      const float pu = static_cast<float>(u) + pr[0], pv = static_cast<float>(v) + pr[1];
      if (!(pu >= 0.0f && pv >= 0.0f && pu <= static_cast<float>(w_ - 1) && pv <= static_cast<float>(h_ - 1)))
        return std::nullopt;
    }
    const cv::Vec2f fl = in_.flow.at<cv::Vec2f>(v, u);
    const double up = u + static_cast<double>(fl[0]), vp = v + static_cast<double>(fl[1]);
    const int iu = pixel_round(up), iv = pixel_round(vp);
    if (iu < 0 || iv < 0 || iu >= w_ || iv >= h_) return std::nullopt;
    const float zp = in_.prev_depth.at<float>(iv, iu);
    if (!std::isfinite(zp)) return std::nullopt;
    return Match{up, vp, iu, iv, zp};
  }

  /// The squared Mahalanobis distance of the per-frame change `d` (world) of the point `pc`
  /// (camera; `rpc` its viewing ray in the world) at depth z, `g` the previous depth's gradient
  /// where the correspondence landed. Anisotropic: along the viewing ray two stereo depths (sigma
  /// grows with z^2) and the previous depth's change over the correspondence's error, across it
  /// the optical flow (grows with z). Squared throughout: one square root per pixel, for the
  /// significance.
  [[nodiscard]] double significance2(const Eigen::Vector3d& d, const Eigen::Vector3d& rpc, const Eigen::Vector3d& pc,
                                     double zd, double g) const {
    const double s_stereo = zd * zd * sigma_over_fb_;
    const double s_ray2 = 2.0 * s_stereo * s_stereo + g * g * sigma_c2_;
    const double s_lat2 = lat2_ * zd * zd;
    const double d2 = d.squaredNorm();
    // Along the viewing ray and across it (squared: no root).
    const double d_dot_ray = d.dot(rpc);
    const double d_ray2 = d_dot_ray * d_dot_ray / pc.squaredNorm();
    const double d_lat2 = std::max(0.0, d2 - d_ray2);
    return (d_ray2 * s_lat2 + d_lat2 * s_ray2) / (s_ray2 * s_lat2);
  }

  const FramePair& in_;
  BackProjector backproject_;
  int w_, h_;
  double sigma_over_fb_;
  Eigen::Matrix3d r_cur_, r_prev_;
  Eigen::Vector3d shift_w_;  ///< the camera's displacement
  double sigma_c2_, inv_dt_, max_speed2_, lat2_, k2_, min_motion2_;
};

}  // namespace

cv::Mat gray_of(const cv::Mat& img) {
  if (img.channels() == 1) return img;
  cv::Mat g;
  cv::cvtColor(img, g, img.channels() == 4 ? cv::COLOR_BGRA2GRAY : cv::COLOR_BGR2GRAY);
  return g;
}

double limit_depth(cv::Mat& depth, double max_depth_m) {
  // The valid share counted in the same pass.
  const int W = depth.cols, H = depth.rows;
  const auto max_depth = static_cast<float>(max_depth_m);
  std::atomic<std::size_t> valid{0};
  cv::parallel_for_(cv::Range(0, H), [&](const cv::Range& rows) {
    std::size_t n = 0;
    for (int v = rows.start; v < rows.end; ++v) {
      float* z = depth.ptr<float>(v);
      for (int u = 0; u < W; ++u) {
        if (z[u] > max_depth) z[u] = kInf;
        n += z[u] != kInf ? 1U : 0U;
      }
    }
    valid += n;
  });
  return static_cast<double>(valid.load()) / static_cast<double>(W * H);
}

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
    for (int v = rows.start; v < rows.end; ++v) {
      const float* d = depth.ptr<float>(v);
      const float* up = v > 0 ? depth.ptr<float>(v - 1) : nullptr;
      const float* dn = v + 1 < h ? depth.ptr<float>(v + 1) : nullptr;
      float* out = g.ptr<float>(v);
      for (int u = 0; u < w; ++u) {
        if (!std::isfinite(d[u])) continue;
        const float gx = diff(u > 0 ? d[u - 1] : kInf, d[u], u + 1 < w ? d[u + 1] : kInf);
        const float gy = diff(up ? up[u] : kInf, d[u], dn ? dn[u] : kInf);
        out[u] = std::max(gx, gy);
      }
    }
  });
  return g;
}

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

double rotation_shift_px(const Eigen::Matrix3d& r_prev_cur, const stereo::StereoCalib& c, int w, int h) {
  double most = 0.0;
  for (const auto& [u, v] : {std::pair{0.0, 0.0}, {w - 1.0, 0.0}, {0.0, h - 1.0}, {w - 1.0, h - 1.0}, {c.cx0, c.cy}}) {
    const auto m = rotated_motion(r_prev_cur * Eigen::Vector3d((u - c.cx0) / c.f, (v - c.cy) / c.f, 1.0), c, u, v);
    if (!m) return std::numeric_limits<double>::infinity();  // turned by 90 degrees or more
    most = std::max(most, std::hypot(static_cast<double>((*m)[0]), static_cast<double>((*m)[1])));
  }
  return most;
}

MotionMaps motion_maps(const FramePair& in, const stereo::StereoCalib& calib, const PerceptionSettings& s) {
  const int W = in.depth.cols, H = in.depth.rows;
  constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
  MotionMaps out;
  out.moving = cv::Mat::zeros(H, W, CV_8U);
  out.residual = cv::Mat(H, W, CV_32F, cv::Scalar(kNaN));
  out.sensor_flow = cv::Mat(H, W, CV_32FC3, cv::Scalar::all(kNaN));
  out.unexplained_flow = out.sensor_flow.clone();
  out.significance = cv::Mat(H, W, CV_32F, cv::Scalar(kNaN));
  AbsResiduals abs_res(W, H);
  const SceneChange change(in, calib, s);
  // Rows in parallel: every pixel writes only its own entries (the residual and the change in
  // one pass over the row).
  std::atomic<std::size_t> with_change{0};
  cv::parallel_for_(cv::Range(0, H), [&](const cv::Range& rows) {
    std::size_t changed = 0;
    for (int v = rows.start; v < rows.end; ++v) {
      const float* z = in.depth.ptr<float>(v);
      abs_res.row(v, z, in.predicted_depth.ptr<float>(v), out.residual.ptr<float>(v));
      for (int u = 0; u < W; ++u) {
        if (std::isfinite(z[u]) && change.pixel(u, v, z[u], out)) ++changed;
      }
    }
    with_change += changed;
  });
  out.median_abs_residual_m = abs_res.median();
  out.with_change = with_change.load();
  return out;
}

std::vector<Cloud4D::Point> cloud_points(const cv::Mat& depth, const cv::Mat& gray, const cv::Mat& color,
                                         const cv::Mat& moving, const Eigen::Isometry3d& t_wc,
                                         const stereo::StereoCalib& calib, int stride) {
  const int W = depth.cols, H = depth.rows;
  const BackProjector camera_point(calib);
  std::vector<Cloud4D::Point> points;
  points.reserve(static_cast<std::size_t>(W / stride + 1) * static_cast<std::size_t>(H / stride + 1));
  for (int v = 0; v < H; v += stride) {
    for (int u = 0; u < W; u += stride) {
      const double z = static_cast<double>(depth.at<float>(v, u));
      if (!std::isfinite(z)) continue;
      const cv::Vec3b bgr = color.empty() ? cv::Vec3b::all(gray.at<std::uint8_t>(v, u)) : color.at<cv::Vec3b>(v, u);
      points.push_back({t_wc * camera_point(u, v, z), bgr, moving.at<std::uint8_t>(v, u) != 0});
    }
  }
  return points;
}

}  // namespace nav4d::perception::detail
