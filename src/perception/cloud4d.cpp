/// @file
/// @brief The 4D cloud's voxel tables: open addressing (absl::flat_hash_map: one cache miss per
/// lookup where std::unordered_map took two or three; the lookups were 7 % of the perception's
/// CPU time on EuRoC MH_01), a cache of the latest voxel, prefetching in batch adds.
#include "nav4d/perception/cloud4d.hpp"

#include <absl/container/flat_hash_map.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <utility>
#include <vector>

#include "nav4d/core/atomic_file.hpp"

namespace nav4d::perception {

namespace {

std::uint64_t voxel_key(const Eigen::Vector3d& p, double edge, std::int64_t bin) {
  const auto q = [&](double v) {
    return static_cast<std::uint64_t>(static_cast<std::int64_t>(std::floor(v / edge)) & 0xFFFF);
  };
  return q(p.x()) | (q(p.y()) << 16) | (q(p.z()) << 32) | (static_cast<std::uint64_t>(bin & 0xFFFF) << 48);
}

}  // namespace

struct Cloud4D::Tables {
  struct Voxel {
    float x = 0, y = 0, z = 0, zeta = 0;
    std::uint32_t n = 0;
    cv::Vec3b bgr;
  };
  struct Last {
    std::uint64_t key = 0;
    Voxel* voxel = nullptr;
  };
  explicit Tables(const PerceptionSettings& settings) : s(settings) {}
  PerceptionSettings s;
  absl::flat_hash_map<std::uint64_t, Voxel> static_voxels, moving_voxels;
  std::size_t dropped = 0;
  // The voxel of the latest static (0) and moving (1) point. An insertion may move the map's
  // elements: it sets its own map's entry to the new element, and no other entry points there.
  std::array<Last, 2> last{};
  std::vector<std::uint64_t> keys;  // scratch of the batch add

  [[nodiscard]] std::size_t size() const { return static_voxels.size() + moving_voxels.size(); }
  [[nodiscard]] std::uint64_t key_of(const Eigen::Vector3d& p, double zeta, bool moving) const {
    return voxel_key(p, s.voxel_m, moving ? static_cast<std::int64_t>(std::floor(zeta / s.zeta_bin_m)) : 0);
  }
  void insert(std::uint64_t key, const Eigen::Vector3d& p, double zeta, const cv::Vec3b& bgr, bool moving) {
    auto& map = moving ? moving_voxels : static_voxels;
    // Neighbouring pixels mostly fall into the voxel of the previous point: no lookup for them.
    Last& l = last[moving ? 1 : 0];
    if (l.voxel == nullptr || l.key != key) {
      auto it = map.find(key);
      if (it == map.end()) {
        if (size() >= s.max_voxels) {
          ++dropped;
          return;
        }
        it = map.emplace(key, Voxel{}).first;
      }
      l = {key, &it->second};
    }
    Voxel& v = *l.voxel;
    // Running mean of the position; latest zeta and colour.
    const auto n = static_cast<float>(v.n);
    v.x = (v.x * n + static_cast<float>(p.x())) / (n + 1);
    v.y = (v.y * n + static_cast<float>(p.y())) / (n + 1);
    v.z = (v.z * n + static_cast<float>(p.z())) / (n + 1);
    v.zeta = static_cast<float>(zeta);
    v.bgr = bgr;
    ++v.n;
  }
};

Cloud4D::Cloud4D(const PerceptionSettings& s) : t_(std::make_unique<Tables>(s)) {}
Cloud4D::~Cloud4D() = default;

std::size_t Cloud4D::size() const { return t_->size(); }
std::size_t Cloud4D::moving_size() const { return t_->moving_voxels.size(); }
std::size_t Cloud4D::dropped() const { return t_->dropped; }

void Cloud4D::add(const Eigen::Vector3d& p, double zeta, const cv::Vec3b& bgr, bool moving) {
  t_->insert(t_->key_of(p, zeta, moving), p, zeta, bgr, moving);
}

void Cloud4D::add(std::span<const Point> points, double zeta) {
  Tables& t = *t_;
  t.keys.resize(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) t.keys[i] = t.key_of(points[i].p_w, zeta, points[i].moving);
  // Some points ahead, to hide a memory access behind the insertions between (16: not tuned).
  constexpr std::size_t kAhead = 16;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const std::size_t a = i + kAhead;
    if (a < points.size() && t.keys[a] != t.keys[a - 1]) {
      (points[a].moving ? t.moving_voxels : t.static_voxels).prefetch(t.keys[a]);
    }
    t.insert(t.keys[i], points[i].p_w, zeta, points[i].bgr, points[i].moving);
  }
}

std::size_t Cloud4D::write_ply(const std::filesystem::path& file) const {
  const std::size_t n = size();
  write_file_atomically(
      file,
      [&](std::ostream& os) {
        os << "ply\nformat binary_little_endian 1.0\ncomment nav4d 4D point cloud: world frame, metres; zeta = c t\n"
           << "element vertex " << n << "\nproperty float x\nproperty float y\nproperty float z\nproperty float zeta\n"
           << "property uchar red\nproperty uchar green\nproperty uchar blue\nproperty uchar moving\nend_header\n";
        // In voxel-key order: the tables' own order depends on their addresses (each salts its
        // layout), and the same run should give the same file.
        std::vector<std::pair<std::uint64_t, const Tables::Voxel*>> order;
        for (const auto* map : {&t_->static_voxels, &t_->moving_voxels}) {
          const unsigned char flag = map == &t_->moving_voxels ? 1 : 0;
          order.clear();
          order.reserve(map->size());
          for (const auto& [k, v] : *map) order.emplace_back(k, &v);
          std::sort(order.begin(), order.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
          // The vertices into one buffer, written at once (a write per field costs more than the
          // sort on a million points).
          constexpr std::size_t kVertex = 4 * sizeof(float) + 4;
          std::vector<char> bytes(order.size() * kVertex);
          char* out = bytes.data();
          for (const auto& [k, v] : order) {
            const float xyz[4] = {v->x, v->y, v->z, v->zeta};
            const unsigned char c[4] = {v->bgr[2], v->bgr[1], v->bgr[0], flag};
            std::memcpy(out, xyz, sizeof xyz);
            std::memcpy(out + sizeof xyz, c, sizeof c);
            out += kVertex;
          }
          os.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
        }
      },
      true);
  return n;
}

}  // namespace nav4d::perception
