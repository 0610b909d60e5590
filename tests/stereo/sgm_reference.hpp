/// @file
/// @brief A plain, unoptimised semi-global matcher written straight from Hirschmüller's
/// definitions (census 9x7, 8 paths, winner-take-all with parabola, left-right check), the oracle
/// that the vectorised SgmMatcher must reproduce exactly (median and speckle filters off). With
/// `bases` (CV_16S), pixel p searches only the disparity indices [bases(p), bases(p) + s.band):
/// the others do not exist for it (no cost, no path value, never a winner), and with
/// s.reject_band_edges a winner on an edge of the band that is not an end of the range is invalid;
/// with s.reject_range_ends, so is one on the range's last disparity (or first, when dmin > 0).
#pragma once

#include <algorithm>
#include <array>
#include <bit>
#include <cstdint>
#include <cstdlib>
#include <limits>
#include <opencv2/core.hpp>
#include <vector>

#include "nav4d/stereo/sgm_matcher.hpp"

namespace nav4d::test {

inline cv::Mat reference_sgm(const cv::Mat& left, const cv::Mat& right, const stereo::SgmSettings& s,
                             const cv::Mat* bases = nullptr) {
  const int w = left.cols, h = left.rows, dn = s.num_disparities, dmin = s.min_disparity;
  const auto searched = [&](int x, int y, int d) {
    if (bases == nullptr) return d >= 0 && d < dn;
    const int b = bases->at<std::int16_t>(y, x);
    return d >= b && d < b + s.band;
  };
  const auto px = [](const cv::Mat& g, int x, int y) {
    return static_cast<int>(g.at<std::uint8_t>(std::clamp(y, 0, g.rows - 1), std::clamp(x, 0, g.cols - 1)));
  };
  // Census: one bit per window pixel (row-major, centre skipped), set where darker than the centre.
  const auto census = [&](const cv::Mat& g) {
    std::vector<std::uint64_t> c(static_cast<std::size_t>(w * h));
    for (int y = 0; y < h; ++y) {
      for (int x = 0; x < w; ++x) {
        std::uint64_t code = 0;
        for (int dy = -3; dy <= 3; ++dy) {
          for (int dx = -4; dx <= 4; ++dx) {
            if (dx == 0 && dy == 0) continue;
            code = (code << 1) | static_cast<std::uint64_t>(px(g, x + dx, y + dy) < px(g, x, y));
          }
        }
        c[static_cast<std::size_t>(y * w + x)] = code;
      }
    }
    return c;
  };
  const auto cl = census(left), cr = census(right);
  const auto at = [&](int x, int y, int d) { return static_cast<std::size_t>((y * w + x) * dn + d); };
  std::vector<int> cost(static_cast<std::size_t>(w * h * dn)), sum(cost.size(), 0), l(cost.size(), 0);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      for (int d = 0; d < dn; ++d) {
        const int xr = std::max(x - d - dmin, 0);
        cost[at(x, y, d)] =
            std::popcount(cl[static_cast<std::size_t>(y * w + x)] ^ cr[static_cast<std::size_t>(y * w + xr)]);
      }
    }
  }
  // Paths: the predecessor of p is p - r.
  std::vector<std::array<int, 2>> dirs = {{1, 0}, {-1, 0}, {0, 1}, {0, -1}};
  if (s.paths == 8) dirs.insert(dirs.end(), {{1, 1}, {-1, -1}, {-1, 1}, {1, -1}});
  for (const auto& r : dirs) {
    const int ys = r[1] >= 0 ? 0 : h - 1, ye = r[1] >= 0 ? h : -1, yi = r[1] >= 0 ? 1 : -1;
    const int xs = r[0] >= 0 ? 0 : w - 1, xe = r[0] >= 0 ? w : -1, xi = r[0] >= 0 ? 1 : -1;
    for (int y = ys; y != ye; y += yi) {
      for (int x = xs; x != xe; x += xi) {
        const int qx = x - r[0], qy = y - r[1];
        const bool inside = qx >= 0 && qx < w && qy >= 0 && qy < h;
        int min_q = 0;
        if (inside) {
          min_q = std::numeric_limits<int>::max();
          for (int d = 0; d < dn; ++d) {
            if (searched(qx, qy, d)) min_q = std::min(min_q, l[at(qx, qy, d)]);
          }
        }
        const int p2 = !inside || !s.adaptive_p2
                           ? s.p2
                           : std::max(s.p1 + 1, s.p2 * 8 / (8 + std::abs(px(left, x, y) - px(left, qx, qy))));
        for (int d = 0; d < dn; ++d) {
          if (!searched(x, y, d)) continue;
          int best = min_q + p2;
          if (inside) {
            if (searched(qx, qy, d)) best = std::min(best, l[at(qx, qy, d)]);
            if (searched(qx, qy, d - 1)) best = std::min(best, l[at(qx, qy, d - 1)] + s.p1);
            if (searched(qx, qy, d + 1)) best = std::min(best, l[at(qx, qy, d + 1)] + s.p1);
          } else {
            best = 0;
          }
          l[at(x, y, d)] = cost[at(x, y, d)] + best - min_q;
          sum[at(x, y, d)] += l[at(x, y, d)];
        }
      }
    }
  }
  const float inf = std::numeric_limits<float>::infinity();
  cv::Mat disp(h, w, CV_32F, cv::Scalar(inf));
  for (int y = 0; y < h; ++y) {
    std::vector<int> best(static_cast<std::size_t>(w), -1),
        cost_r(static_cast<std::size_t>(w), std::numeric_limits<int>::max()), disp_r(static_cast<std::size_t>(w), -1);
    for (int x = 0; x < w; ++x) {
      int k = -1;
      for (int d = 0; d < dn; ++d) {
        if (searched(x, y, d) && (k < 0 || sum[at(x, y, d)] < sum[at(x, y, k)])) k = d;
      }
      const int mn = sum[at(x, y, k)];
      if (s.reject_range_ends && (k == dn - 1 || (dmin > 0 && k == 0))) continue;  // stays invalid
      if (bases != nullptr && s.reject_band_edges) {
        const int b = bases->at<std::int16_t>(y, x);
        if ((k == b && b > 0) || (k == b + s.band - 1 && b + s.band < dn)) continue;  // stays invalid
      }
      float sub = 0.0f;
      if (searched(x, y, k - 1) && searched(x, y, k + 1)) {
        const int lo = sum[at(x, y, k - 1)], hi = sum[at(x, y, k + 1)];
        const int den = lo - 2 * mn + hi;
        if (den > 0) sub = std::clamp(0.5f * static_cast<float>(lo - hi) / static_cast<float>(den), -0.5f, 0.5f);
      }
      disp.at<float>(y, x) = static_cast<float>(k + dmin) + sub;
      best[static_cast<std::size_t>(x)] = k;
      const int xr = x - k - dmin;
      if (s.right_view == stereo::RightView::kFromLeft && xr >= 0 && mn < cost_r[static_cast<std::size_t>(xr)]) {
        cost_r[static_cast<std::size_t>(xr)] = mn;
        disp_r[static_cast<std::size_t>(xr)] = k;
      }
    }
    if (s.right_view == stereo::RightView::kSearch) {
      for (int xr = 0; xr < w; ++xr) {
        for (int d = 0; d < dn && xr + d + dmin < w; ++d) {
          if (!searched(xr + d + dmin, y, d)) continue;
          const int v = sum[at(xr + d + dmin, y, d)];
          if (v < cost_r[static_cast<std::size_t>(xr)]) {
            cost_r[static_cast<std::size_t>(xr)] = v;
            disp_r[static_cast<std::size_t>(xr)] = d;
          }
        }
      }
    }
    if (s.lr_max_diff < 0) continue;
    for (int x = 0; x < w; ++x) {
      const int k = best[static_cast<std::size_t>(x)];
      if (k < 0) continue;
      const int xr = x - k - dmin;
      if (xr < 0 || disp_r[static_cast<std::size_t>(xr)] < 0 ||
          std::abs(disp_r[static_cast<std::size_t>(xr)] - k) > s.lr_max_diff) {
        disp.at<float>(y, x) = inf;
      }
    }
  }
  return disp;
}

}  // namespace nav4d::test
