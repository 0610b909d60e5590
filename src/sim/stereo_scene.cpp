/// @file
/// @brief Ray casting of the textured stereo scene.
#include "nav4d/sim/stereo_scene.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/core/utility.hpp>
#include <random>
#include <string>

#include "nav4d/core/error.hpp"

namespace nav4d::sim {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

std::uint32_t hash3(std::int64_t x, std::int64_t y, std::int64_t z, std::uint32_t seed) {
  auto h = static_cast<std::uint64_t>(x) * 0x9E3779B97F4A7C15ULL ^
           static_cast<std::uint64_t>(y) * 0xC2B2AE3D27D4EB4FULL ^
           static_cast<std::uint64_t>(z) * 0x165667B19E3779F9ULL ^ (static_cast<std::uint64_t>(seed) << 32);
  h ^= h >> 33;
  h *= 0xFF51AFD7ED558CCDULL;
  h ^= h >> 33;
  h *= 0xC4CEB9FE1A85EC53ULL;
  h ^= h >> 33;
  return static_cast<std::uint32_t>(h);
}

/// Trilinear value noise in [0, 1] with smoothstep weights.
double value_noise(const Eigen::Vector3d& p, std::uint32_t seed) {
  const double fx = std::floor(p.x()), fy = std::floor(p.y()), fz = std::floor(p.z());
  const auto ix = static_cast<std::int64_t>(fx), iy = static_cast<std::int64_t>(fy), iz = static_cast<std::int64_t>(fz);
  auto smooth = [](double u) { return u * u * (3.0 - 2.0 * u); };
  const double u = smooth(p.x() - fx), v = smooth(p.y() - fy), w = smooth(p.z() - fz);
  double acc = 0.0;
  for (int c = 0; c < 8; ++c) {
    const int dx = c & 1, dy = (c >> 1) & 1, dz = (c >> 2) & 1;
    const double weight = (dx ? u : 1 - u) * (dy ? v : 1 - v) * (dz ? w : 1 - w);
    acc += weight * static_cast<double>(hash3(ix + dx, iy + dy, iz + dz, seed) & 0xFFFFFF) / 16777215.0;
  }
  return acc;
}

/// Grey level of a surface point: three octaves of noise, shaded by the surface normal.
double shade(const Eigen::Vector3d& p, const Eigen::Vector3d& n, std::uint32_t seed, double scale) {
  const Eigen::Vector3d q = p / scale;
  const double tex =
      0.5 * value_noise(q, seed) + 0.3 * value_noise(q * 0.37, seed + 17) + 0.2 * value_noise(q * 0.11, seed + 91);
  const Eigen::Vector3d light = Eigen::Vector3d(0.3, 0.5, 0.81).normalized();
  const double lambert = 0.55 + 0.45 * std::abs(n.dot(light));
  return std::clamp(255.0 * (0.1 + 0.9 * tex) * lambert, 0.0, 255.0);
}

struct Hit {
  double t = kInf;
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
  Eigen::Vector3d shift = Eigen::Vector3d::Zero();  ///< the object's displacement: texture moves with it
  std::uint32_t seed = 0;
  std::uint16_t id = 0;
};

void hit_box(const Eigen::Vector3d& o, const Eigen::Vector3d& d, const Eigen::Vector3d& bmin,
             const Eigen::Vector3d& bmax, std::uint32_t seed, std::uint16_t id, Hit& best) {
  double t0 = -kInf, t1 = kInf;
  int axis = 0;
  for (int a = 0; a < 3; ++a) {
    if (std::abs(d[a]) < 1e-15) {
      if (o[a] < bmin[a] || o[a] > bmax[a]) return;
      continue;
    }
    double ta = (bmin[a] - o[a]) / d[a], tb = (bmax[a] - o[a]) / d[a];
    if (ta > tb) std::swap(ta, tb);
    if (ta > t0) {
      t0 = ta;
      axis = a;
    }
    t1 = std::min(t1, tb);
  }
  if (t0 > t1 || t0 <= 1e-9 || t0 >= best.t) return;
  best.t = t0;
  best.normal = Eigen::Vector3d::Zero();
  best.normal[axis] = d[axis] > 0 ? -1.0 : 1.0;
  best.seed = seed;
  best.id = id;
}

void hit_sphere(const Eigen::Vector3d& o, const Eigen::Vector3d& d, const Eigen::Vector3d& c, double r,
                std::uint32_t seed, std::uint16_t id, Hit& best) {
  const Eigen::Vector3d oc = o - c;
  const double b = oc.dot(d);
  const double disc = b * b - (oc.squaredNorm() - r * r);
  if (disc < 0) return;
  const double t = -b - std::sqrt(disc);
  if (t <= 1e-9 || t >= best.t) return;
  best.t = t;
  best.normal = (o + t * d - c) / r;
  best.seed = seed;
  best.id = id;
}

Hit cast(const StereoScene& s, double time, const Eigen::Vector3d& o, const Eigen::Vector3d& d) {
  Hit best;
  // Room: the ray leaves the inside through the nearest wall.
  for (int a = 0; a < 3; ++a) {
    if (std::abs(d[a]) < 1e-15) continue;
    const double wall = d[a] > 0 ? s.room_max[a] : s.room_min[a];
    const double t = (wall - o[a]) / d[a];
    if (t > 1e-9 && t < best.t) {
      best.t = t;
      best.normal = Eigen::Vector3d::Zero();
      best.normal[a] = d[a] > 0 ? -1.0 : 1.0;
      best.seed = 1000u + static_cast<std::uint32_t>(2 * a + (d[a] > 0 ? 1 : 0));
      best.id = 0;
    }
  }
  std::uint16_t id = 1;
  for (const auto& b : s.boxes) {
    const Eigen::Vector3d shift = b.velocity * time;
    const std::uint16_t before = best.id;
    const double t_before = best.t;
    hit_box(o, d, b.min + shift, b.max + shift, b.texture_seed, id++, best);
    if (best.t != t_before || best.id != before) best.shift = shift;
  }
  for (const auto& sp : s.spheres) {
    const double t_before = best.t;
    hit_sphere(o, d, sp.center + sp.velocity * time, sp.radius, sp.texture_seed, id++, best);
    if (best.t != t_before) best.shift = sp.velocity * time;
  }
  return best;
}

}  // namespace

StereoScene StereoScene::default_scene() {
  StereoScene s;
  s.boxes.push_back({{2.0, -1.5, 0.0}, {2.8, -0.5, 1.2}, Eigen::Vector3d::Zero(), 11});
  s.boxes.push_back({{3.5, 0.8, 0.0}, {4.5, 2.2, 0.8}, Eigen::Vector3d::Zero(), 12});
  s.boxes.push_back({{-3.0, 2.0, 0.0}, {-2.0, 3.0, 2.0}, Eigen::Vector3d::Zero(), 13});
  s.spheres.push_back({{2.5, 1.0, 1.6}, 0.45, Eigen::Vector3d::Zero(), 21});
  s.spheres.push_back({{1.6, 0.2, 0.5}, 0.35, Eigen::Vector3d::Zero(), 22});
  return s;
}

StereoRigModel StereoRigModel::resized(int new_width, int new_height) const {
  StereoRigModel r = *this;
  r.f = f * new_width / width;
  r.width = new_width;
  r.height = new_height;
  r.cx = (new_width - 1) / 2.0;
  r.cy = (new_height - 1) / 2.0;
  r.validate();
  return r;
}

void StereoRigModel::validate() const {
  if (width < 16 || height < 16 || width > 8192 || height > 8192) {
    throw InvalidArgument("stereo rig size " + std::to_string(width) + "x" + std::to_string(height) +
                          " must be within 16..8192 px");
  }
  if (!(f > 0) || !(baseline_m > 0)) throw InvalidArgument("stereo rig focal length and baseline must be > 0");
  if (noise_sigma < 0 || supersample < 1 || supersample > 8) {
    throw InvalidArgument("stereo rig noise_sigma must be >= 0 and supersample in 1..8");
  }
}

Eigen::Isometry3d look_at(const Eigen::Vector3d& eye, const Eigen::Vector3d& target) {
  const Eigen::Vector3d z = (target - eye).normalized();
  Eigen::Vector3d x = z.cross(Eigen::Vector3d::UnitZ());
  if (x.norm() < 1e-9) x = Eigen::Vector3d::UnitX();
  x.normalize();
  const Eigen::Vector3d y = z.cross(x);  // image down = world down
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear().col(0) = x;
  T.linear().col(1) = y;
  T.linear().col(2) = z;
  T.translation() = eye;
  return T;
}

RenderedPair render_stereo(const StereoScene& scene, const StereoRigModel& rig, const Eigen::Isometry3d& T_world_camera,
                           double t, std::uint64_t seed) {
  rig.validate();
  RenderedPair out;
  out.left.create(rig.height, rig.width, CV_8U);
  out.right.create(rig.height, rig.width, CV_8U);
  out.depth.create(rig.height, rig.width, CV_32F);
  out.disparity.create(rig.height, rig.width, CV_32F);
  out.object_id.create(rig.height, rig.width, CV_16U);
  const Eigen::Matrix3d R = T_world_camera.linear();
  const Eigen::Vector3d o_left = T_world_camera.translation();
  const Eigen::Vector3d o_right = o_left + R.col(0) * rig.baseline_m;
  const int ss = rig.supersample;
  cv::parallel_for_(cv::Range(0, rig.height), [&](const cv::Range& range) {
    for (int v = range.start; v < range.end; ++v) {
      // One generator per row: the noise does not depend on how the rows are split among
      // threads (the split varies from run to run), so a rendering is reproducible.
      std::mt19937_64 rng(seed * std::uint64_t{1000003} + static_cast<std::uint64_t>(v));
      std::normal_distribution<double> noise(0.0, rig.noise_sigma > 0 ? rig.noise_sigma : 1.0);
      for (int u = 0; u < rig.width; ++u) {
        for (int view = 0; view < 2; ++view) {
          const Eigen::Vector3d& o = view == 0 ? o_left : o_right;
          double sum = 0.0;
          for (int sy = 0; sy < ss; ++sy) {
            for (int sx = 0; sx < ss; ++sx) {
              const double pu = u + (sx + 0.5) / ss - 0.5, pv = v + (sy + 0.5) / ss - 0.5;
              const Eigen::Vector3d d =
                  (R * Eigen::Vector3d((pu - rig.cx) / rig.f, (pv - rig.cy) / rig.f, 1.0)).normalized();
              const Hit h = cast(scene, t, o, d);
              if (std::isfinite(h.t)) sum += shade(o + h.t * d - h.shift, h.normal, h.seed, scene.texture_scale_m);
            }
          }
          double g = sum / (ss * ss);
          if (rig.noise_sigma > 0) g += noise(rng);
          const auto grey = static_cast<std::uint8_t>(std::clamp(std::lround(g), 0L, 255L));
          (view == 0 ? out.left : out.right).at<std::uint8_t>(v, u) = grey;
        }
        // Exact truth at the pixel centre of the left view.
        const Eigen::Vector3d ray_c((u - rig.cx) / rig.f, (v - rig.cy) / rig.f, 1.0);
        const Eigen::Vector3d d = (R * ray_c).normalized();
        const Hit h = cast(scene, t, o_left, d);
        const double z = std::isfinite(h.t) ? h.t / ray_c.norm() : kInf;
        out.depth.at<float>(v, u) = static_cast<float>(z);
        out.disparity.at<float>(v, u) = static_cast<float>(rig.f * rig.baseline_m / z);
        out.object_id.at<std::uint16_t>(v, u) = h.id;
      }
    }
  });
  return out;
}

RenderedPair default_stereo_view() {
  return render_stereo(StereoScene::default_scene(), StereoRigModel{}, look_at({-2.0, -0.3, 1.4}, {3.0, 0.3, 0.9}));
}

}  // namespace nav4d::sim
