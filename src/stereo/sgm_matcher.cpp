/// @file
/// @brief Semi-global matching (Hirschmüller 2008) on census costs (Zabih & Woodfill 1994).
#include "nav4d/stereo/sgm_matcher.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <limits>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <thread>

#include "nav4d/core/error.hpp"

namespace nav4d::stereo {
namespace {

constexpr std::uint16_t kPad = 0x3FFF;  // sentinel beyond the disparity range
constexpr int kCensusW = 9;
constexpr int kCensusH = 7;

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__SANITIZE_ADDRESS__)
#define NAV4D_CLONES __attribute__((target_clones("arch=x86-64-v3", "default")))
#else
#define NAV4D_CLONES
#endif

/// One step of a path: Lout[d] = C[d] + min(Lp[d], Lp[d-1]+P1, Lp[d+1]+P1, minLp+P2) - minLp,
/// S[d] (+)= Lout[d]. Lp and Lout have one padding entry on each side (index -1 and D).
/// Returns min_d Lout[d].
NAV4D_CLONES
std::uint16_t path_step(const std::uint8_t* __restrict c, const std::uint16_t* __restrict lp,
                        std::uint16_t min_lp, std::uint16_t* __restrict lout,
                        std::uint16_t* __restrict s, int d_count, std::uint16_t p1, std::uint16_t p2,
                        bool first) {
  const std::uint16_t jump = static_cast<std::uint16_t>(min_lp + p2);
  std::uint16_t mn = 0xFFFF;
  for (int d = 0; d < d_count; ++d) {
    std::uint16_t v = lp[d];
    const std::uint16_t a = static_cast<std::uint16_t>(lp[d - 1] + p1);
    const std::uint16_t b = static_cast<std::uint16_t>(lp[d + 1] + p1);
    v = v < a ? v : a;
    v = v < b ? v : b;
    v = v < jump ? v : jump;
    v = static_cast<std::uint16_t>(v - min_lp + c[d]);
    lout[d] = v;
    s[d] = first ? v : static_cast<std::uint16_t>(s[d] + v);
    mn = v < mn ? v : mn;
  }
  return mn;
}

/// Hamming costs of one row: out[x * dn + d] = popcount(cl[x] ^ cr[x - d - dmin]); columns left of
/// the right image's border reuse its first column.
NAV4D_CLONES
void cost_row(const std::uint64_t* __restrict cl, const std::uint64_t* __restrict cr, int w, int dn, int dmin,
              std::uint8_t* __restrict out) {
  for (int x = 0; x < w; ++x) {
    std::uint8_t* c = out + static_cast<std::size_t>(x) * static_cast<std::size_t>(dn);
    const std::uint64_t a = cl[x];
    for (int d = 0; d < dn; ++d) {
      const int xr = x - d - dmin;
      c[d] = static_cast<std::uint8_t>(__builtin_popcountll(a ^ cr[xr > 0 ? xr : 0]));
    }
  }
}

/// Winner takes all on one row of aggregated costs: left disparities with subpixel parabola and
/// the uniqueness test (invalid = inf), and the right view's integer winners (-1 = none) for the
/// left-right check. `total` is scratch of w * dn entries.
NAV4D_CLONES
void wta_row(const std::uint16_t* __restrict sa, const std::uint16_t* __restrict sb, int w, int dn, int dmin,
             int uniqueness, std::uint16_t* __restrict total, float* __restrict dl, short* __restrict dr) {
  const float inf = std::numeric_limits<float>::infinity();
  const std::size_t n = static_cast<std::size_t>(w) * static_cast<std::size_t>(dn);
  for (std::size_t i = 0; i < n; ++i) total[i] = static_cast<std::uint16_t>(sa[i] + sb[i]);
  for (int x = 0; x < w; ++x) {
    const std::uint16_t* t = total + static_cast<std::size_t>(x) * static_cast<std::size_t>(dn);
    std::uint16_t mn = 0xFFFF;
    for (int d = 0; d < dn; ++d) mn = t[d] < mn ? t[d] : mn;
    int best = 0;
    while (t[best] != mn) ++best;
    std::uint16_t second = 0xFFFF;
    for (int d = 0; d < best - 1; ++d) second = t[d] < second ? t[d] : second;
    for (int d = best + 2; d < dn; ++d) second = t[d] < second ? t[d] : second;
    if (static_cast<int>(second) * 100 < static_cast<int>(mn) * (100 + uniqueness)) {
      dl[x] = inf;
      continue;
    }
    float sub = 0.0f;
    if (best > 0 && best < dn - 1) {
      const int a = t[best - 1];
      const int c = t[best + 1];
      const int den = a - 2 * static_cast<int>(mn) + c;
      if (den > 0) sub = std::clamp(0.5f * static_cast<float>(a - c) / static_cast<float>(den), -0.5f, 0.5f);
    }
    dl[x] = static_cast<float>(best + dmin) + sub;
  }
  // Right view: pixel xr sees left pixel xr + d + dmin at disparity d.
  for (int xr = 0; xr < w; ++xr) {
    std::uint16_t mn = 0xFFFF;
    int best = -1;
    const int dmax = std::min(dn, w - xr - dmin);
    for (int d = 0; d < dmax; ++d) {
      const std::uint16_t v = total[static_cast<std::size_t>(xr + d + dmin) * static_cast<std::size_t>(dn) + static_cast<std::size_t>(d)];
      if (v < mn) {
        mn = v;
        best = d;
      }
    }
    dr[xr] = static_cast<short>(best);
  }
}

/// Census bits of one row: for each window offset (row-major, centre skipped) one bit, set where
/// the neighbour is darker than the centre. `rows` points at the kCensusH padded rows around y.
NAV4D_CLONES
void census_row(const std::uint8_t* const* rows, int w, std::uint64_t* __restrict out) {
  for (int x = 0; x < w; ++x) out[x] = 0;
  const std::uint8_t* center = rows[kCensusH / 2] + kCensusW / 2;
  for (int dy = 0; dy < kCensusH; ++dy) {
    for (int dx = 0; dx < kCensusW; ++dx) {
      if (dy == kCensusH / 2 && dx == kCensusW / 2) continue;
      const std::uint8_t* nb = rows[dy] + dx;
      for (int x = 0; x < w; ++x) out[x] = (out[x] << 1) | static_cast<std::uint64_t>(nb[x] < center[x]);
    }
  }
}

/// Census transform with a 9x7 window on a border-replicated gray image.
void census(const cv::Mat& gray, std::vector<std::uint64_t>& out) {
  cv::Mat padded;
  cv::copyMakeBorder(gray, padded, kCensusH / 2, kCensusH / 2, kCensusW / 2, kCensusW / 2,
                     cv::BORDER_REPLICATE);
  const int w = gray.cols;
  const int h = gray.rows;
  out.resize(static_cast<std::size_t>(w) * static_cast<std::size_t>(h));
  cv::parallel_for_(cv::Range(0, h), [&](const cv::Range& r) {
    std::array<const std::uint8_t*, kCensusH> rows{};
    for (int y = r.start; y < r.end; ++y) {
      for (int dy = 0; dy < kCensusH; ++dy) rows[static_cast<std::size_t>(dy)] = padded.ptr<std::uint8_t>(y + dy);
      census_row(rows.data(), w, out.data() + static_cast<std::size_t>(y) * static_cast<std::size_t>(w));
    }
  });
}

cv::Mat to_gray(const cv::Mat& img) {
  cv::Mat g;
  if (img.channels() == 3) {
    cv::cvtColor(img, g, cv::COLOR_BGR2GRAY);
  } else if (img.channels() == 4) {
    cv::cvtColor(img, g, cv::COLOR_BGRA2GRAY);
  } else {
    g = img;
  }
  if (g.depth() != CV_8U) g.convertTo(g, CV_8U);
  return g;
}

struct Dir {
  int dx;
  int dy;
};

/// One sweep (forward: top-down, left-right; backward: the reverse) aggregating `dirs` into `s`.
void sweep(const std::uint8_t* cost, std::uint16_t* s, const cv::Mat& gray, int w, int h, int dn,
           const std::vector<Dir>& dirs, bool forward, const SgmSettings& st) {
  const int stride = dn + 2;
  const auto nd = dirs.size();
  // prev[dir] holds the previous row's L (for vertical/diagonal) or previous pixel's L
  // (horizontal), with padding; cur[dir] the current row's.
  std::vector<std::vector<std::uint16_t>> prev(nd), cur(nd);
  std::vector<std::vector<std::uint16_t>> prev_min(nd), cur_min(nd);
  for (std::size_t k = 0; k < nd; ++k) {
    prev[k].assign(static_cast<std::size_t>(w + 2) * static_cast<std::size_t>(stride), kPad);
    cur[k].assign(static_cast<std::size_t>(w + 2) * static_cast<std::size_t>(stride), kPad);
    prev_min[k].assign(static_cast<std::size_t>(w + 2), 0);
    cur_min[k].assign(static_cast<std::size_t>(w + 2), 0);
  }
  const auto p1 = static_cast<std::uint16_t>(st.p1);
  std::array<std::uint16_t, 258> zero_row{};  // stride <= 256 + 2
  zero_row[0] = kPad;
  zero_row[static_cast<std::size_t>(stride - 1)] = kPad;
  for (int yi = 0; yi < h; ++yi) {
    const int y = forward ? yi : h - 1 - yi;
    const std::uint8_t* grow = gray.ptr<std::uint8_t>(y);
    for (int xi = 0; xi < w; ++xi) {
      const int x = forward ? xi : w - 1 - xi;
      const std::size_t cell = (static_cast<std::size_t>(y) * static_cast<std::size_t>(w) + static_cast<std::size_t>(x));
      const std::uint8_t* c = cost + cell * static_cast<std::size_t>(dn);
      std::uint16_t* sp = s + cell * static_cast<std::size_t>(dn);
      for (std::size_t k = 0; k < nd; ++k) {
        // The predecessor along the path, in sweep order.
        const int px = x - (forward ? dirs[k].dx : -dirs[k].dx);
        const int py = y - (forward ? dirs[k].dy : -dirs[k].dy);
        const bool horizontal = dirs[k].dy == 0;
        const bool inside = px >= 0 && px < w && py >= 0 && py < h;
        const std::uint16_t* lp;
        std::uint16_t min_lp;
        if (!inside) {
          lp = zero_row.data() + 1;
          min_lp = 0;
        } else if (horizontal) {
          lp = cur[k].data() + static_cast<std::size_t>(px + 1) * static_cast<std::size_t>(stride) + 1;
          min_lp = cur_min[k][static_cast<std::size_t>(px + 1)];
        } else {
          lp = prev[k].data() + static_cast<std::size_t>(px + 1) * static_cast<std::size_t>(stride) + 1;
          min_lp = prev_min[k][static_cast<std::size_t>(px + 1)];
        }
        std::uint16_t p2 = static_cast<std::uint16_t>(st.p2);
        if (st.adaptive_p2 && inside) {
          const int step = std::abs(static_cast<int>(grow[x]) - static_cast<int>(gray.ptr<std::uint8_t>(py)[px]));
          p2 = static_cast<std::uint16_t>(std::max(st.p1 + 1, st.p2 * 8 / (8 + step)));
        }
        std::uint16_t* lout = cur[k].data() + static_cast<std::size_t>(x + 1) * static_cast<std::size_t>(stride) + 1;
        cur_min[k][static_cast<std::size_t>(x + 1)] =
            path_step(c, lp, min_lp, lout, sp, dn, p1, p2, k == 0);
      }
    }
    for (std::size_t k = 0; k < nd; ++k) {
      std::swap(prev[k], cur[k]);
      std::swap(prev_min[k], cur_min[k]);
    }
  }
}

}  // namespace

void SgmSettings::validate(const cv::Size& size) const {
  if (num_disparities < 1 || num_disparities > 256) {
    throw InvalidArgument("num_disparities = " + std::to_string(num_disparities) + " must be in [1, 256]");
  }
  if (min_disparity < 0) {
    throw InvalidArgument("min_disparity = " + std::to_string(min_disparity) + " must be >= 0");
  }
  if (min_disparity + num_disparities >= size.width) {
    throw InvalidArgument("disparity range " + std::to_string(min_disparity) + ".." +
                          std::to_string(min_disparity + num_disparities) +
                          " must be narrower than the image width " + std::to_string(size.width));
  }
  if (paths != 4 && paths != 8) throw InvalidArgument("paths = " + std::to_string(paths) + " must be 4 or 8");
  if (p1 < 0 || p2 <= p1 || p2 > 1000) {
    throw InvalidArgument("penalties must satisfy 0 <= P1 < P2 <= 1000; got P1 = " + std::to_string(p1) +
                          ", P2 = " + std::to_string(p2));
  }
  if (median != 0 && median != 3 && median != 5) {
    throw InvalidArgument("median = " + std::to_string(median) + " must be 0, 3 or 5");
  }
  if (threads < 1 || threads > 64) throw InvalidArgument("threads = " + std::to_string(threads) + " must be in [1, 64]");
  if (uniqueness_percent < 0 || uniqueness_percent > 100) {
    throw InvalidArgument("uniqueness_percent must be in [0, 100]");
  }
}

SgmMatcher::SgmMatcher(SgmSettings settings) : s_(settings) {}

bool SgmMatcher::uses_avx2() {
#if defined(__x86_64__) && defined(__GNUC__)
  return __builtin_cpu_supports("avx2");
#else
  return false;
#endif
}

DisparityResult SgmMatcher::match(const cv::Mat& left, const cv::Mat& right) {
  if (left.empty() || right.empty()) throw InvalidArgument("stereo images must not be empty");
  if (left.size() != right.size()) {
    throw InvalidArgument("left image is " + std::to_string(left.cols) + "x" + std::to_string(left.rows) +
                          " but right image is " + std::to_string(right.cols) + "x" + std::to_string(right.rows));
  }
  if (left.channels() != right.channels()) {
    throw InvalidArgument("left and right images have different channel counts (" +
                          std::to_string(left.channels()) + " vs " + std::to_string(right.channels()) + ")");
  }
  s_.validate(left.size());
  const auto t0 = std::chrono::steady_clock::now();
  const cv::Mat gl = to_gray(left);
  const cv::Mat gr = to_gray(right);
  const int w = gl.cols;
  const int h = gl.rows;
  const int dn = s_.num_disparities;
  const int dmin = s_.min_disparity;
  const std::size_t cells = static_cast<std::size_t>(w) * static_cast<std::size_t>(h);
  const std::size_t vol = cells * static_cast<std::size_t>(dn);
  if (cost_.size() < vol) {
    cost_.resize(vol);
    sum_a_.resize(vol);
    sum_b_.resize(vol);
  }
  const int old_threads = cv::getNumThreads();
  cv::setNumThreads(s_.threads);
  census(gl, census_l_);
  census(gr, census_r_);
  // Matching cost: Hamming distance of census codes; left x matches right x - d.
  cv::parallel_for_(cv::Range(0, h), [&](const cv::Range& r) {
    for (int y = r.start; y < r.end; ++y) {
      const std::size_t row = static_cast<std::size_t>(y) * static_cast<std::size_t>(w);
      cost_row(census_l_.data() + row, census_r_.data() + row, w, dn, dmin, cost_.data() + row * static_cast<std::size_t>(dn));
    }
  });
  std::vector<Dir> fwd = {{1, 0}, {0, 1}};
  if (s_.paths == 8) {
    fwd.push_back({1, 1});
    fwd.push_back({-1, 1});
  }
  // Backward sweep mirrors the directions.
  const std::vector<Dir>& bwd = fwd;
  if (s_.threads >= 2) {
    std::thread tb([&] { sweep(cost_.data(), sum_b_.data(), gl, w, h, dn, bwd, false, s_); });
    sweep(cost_.data(), sum_a_.data(), gl, w, h, dn, fwd, true, s_);
    tb.join();
  } else {
    sweep(cost_.data(), sum_a_.data(), gl, w, h, dn, fwd, true, s_);
    sweep(cost_.data(), sum_b_.data(), gl, w, h, dn, bwd, false, s_);
  }
  // Winner takes all, subpixel parabola, uniqueness; right disparities for the LR check.
  cv::Mat disp(h, w, CV_32F);
  cv::Mat disp_r(h, w, CV_16S, cv::Scalar(-1));
  const float inf = std::numeric_limits<float>::infinity();
  cv::parallel_for_(cv::Range(0, h), [&](const cv::Range& r) {
    std::vector<std::uint16_t> total(static_cast<std::size_t>(w) * static_cast<std::size_t>(dn));
    for (int y = r.start; y < r.end; ++y) {
      const std::size_t base = static_cast<std::size_t>(y) * static_cast<std::size_t>(w) * static_cast<std::size_t>(dn);
      wta_row(sum_a_.data() + base, sum_b_.data() + base, w, dn, dmin, s_.uniqueness_percent, total.data(),
              disp.ptr<float>(y), disp_r.ptr<short>(y));
    }
  });
  if (s_.lr_max_diff >= 0) {
    for (int y = 0; y < h; ++y) {
      float* dl = disp.ptr<float>(y);
      const short* dr = disp_r.ptr<short>(y);
      for (int x = 0; x < w; ++x) {
        if (!std::isfinite(dl[x])) continue;
        const int xr = x - static_cast<int>(std::lround(dl[x]));
        if (xr < 0 || dr[xr] < 0 || std::abs(static_cast<float>(dr[xr] + dmin) - dl[x]) > static_cast<float>(s_.lr_max_diff) + 0.5f) dl[x] = inf;
      }
    }
  }
  if (s_.median > 0) {
    // Median over valid pixels only: invalid become -1 for the filter, then back to inf.
    cv::Mat tmp = disp.clone();
    tmp.setTo(-1.0f, disp == inf);
    cv::Mat med;
    cv::medianBlur(tmp, med, s_.median);
    med.copyTo(disp, disp != inf);
    disp.setTo(inf, med < 0);
  }
  if (s_.speckle_window > 0) {
    cv::Mat d16;
    disp.convertTo(d16, CV_16S, 16.0);
    d16.setTo(-16, disp == inf);
    cv::filterSpeckles(d16, -16, s_.speckle_window, s_.speckle_range * 16.0);
    disp.setTo(inf, d16 == -16);
  }
  if (s_.fill) fill_invalid(disp);
  cv::setNumThreads(old_threads);
  DisparityResult out;
  out.disparity = disp;
  out.valid_share = static_cast<double>(cv::countNonZero(disp != inf)) / static_cast<double>(cells);
  out.compute_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

void fill_invalid(cv::Mat& disparity) {
  CV_Assert(disparity.type() == CV_32F);
  for (int y = 0; y < disparity.rows; ++y) {
    float* d = disparity.ptr<float>(y);
    const int w = disparity.cols;
    std::vector<float> left(static_cast<std::size_t>(w)), right(static_cast<std::size_t>(w));
    float last = std::numeric_limits<float>::infinity();
    for (int x = 0; x < w; ++x) {
      if (std::isfinite(d[x])) last = d[x];
      left[static_cast<std::size_t>(x)] = last;
    }
    last = std::numeric_limits<float>::infinity();
    for (int x = w - 1; x >= 0; --x) {
      if (std::isfinite(d[x])) last = d[x];
      right[static_cast<std::size_t>(x)] = last;
    }
    for (int x = 0; x < w; ++x) {
      if (!std::isfinite(d[x])) d[x] = std::min(left[static_cast<std::size_t>(x)], right[static_cast<std::size_t>(x)]);
    }
  }
}

}  // namespace nav4d::stereo
