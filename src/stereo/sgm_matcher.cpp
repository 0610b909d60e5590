/// @file
/// @brief Semi-global matching (Hirschmüller 2008) on census costs (Zabih & Woodfill 1994): the
/// driver, level by level (pyramid, bands, census and costs, the two sweeps with the selection,
/// filters). The stages are in src/stereo/sgm/, one file per stage or mechanism.
#include "nav4d/stereo/sgm_matcher.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <memory>
#include <new>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <utility>

#include "nav4d/core/error.hpp"
#include "nav4d/core/format.hpp"
#include "nav4d/core/memory.hpp"
#include "nav4d/core/parallel.hpp"
#include "sgm/aggregate.hpp"
#include "sgm/census.hpp"
#include "sgm/cost.hpp"
#include "sgm/filters.hpp"
#include "sgm/row_handoff.hpp"
#include "sgm/select.hpp"
#include "sgm/simd.hpp"

namespace nav4d::stereo {

using namespace detail;  // the matcher's own private stages (src/stereo/sgm/)

void SgmSettings::validate(const cv::Size& size) const {
  if (num_disparities < 1 || num_disparities > 256) {
    throw InvalidArgument("num_disparities = " + std::to_string(num_disparities) + " must be in [1, 256]");
  }
  if (min_disparity < 0) {
    throw InvalidArgument("min_disparity = " + std::to_string(min_disparity) + " must be >= 0");
  }
  if (min_disparity + num_disparities >= size.width) {
    throw InvalidArgument("disparity range " + std::to_string(min_disparity) + ".." +
                          std::to_string(min_disparity + num_disparities) + " must be narrower than the image width " +
                          std::to_string(size.width));
  }
  if (paths != 4 && paths != 8) throw InvalidArgument("paths = " + std::to_string(paths) + " must be 4 or 8");
  if (coarse_paths != 0 && coarse_paths != 4 && coarse_paths != 8) {
    throw InvalidArgument("coarse_paths = " + std::to_string(coarse_paths) + " must be 0 (as paths), 4 or 8");
  }
  if (p1 < 0 || p2 <= p1 || p2 > 1000) {
    throw InvalidArgument("penalties must satisfy 0 <= P1 < P2 <= 1000; got P1 = " + std::to_string(p1) +
                          ", P2 = " + std::to_string(p2));
  }
  if (median != 0 && median != 3 && median != 5) {
    throw InvalidArgument("median = " + std::to_string(median) + " must be 0, 3 or 5");
  }
  if (threads < 1 || threads > 64)
    throw InvalidArgument("threads = " + std::to_string(threads) + " must be in [1, 64]");
  if (uniqueness_percent < 0 || uniqueness_percent > 100) {
    throw InvalidArgument("uniqueness_percent must be in [0, 100]");
  }
  if (levels < 0 || levels > 4) throw InvalidArgument("levels = " + std::to_string(levels) + " must be in [0, 4]");
  if (band < kLanes || band > 256 || band % kLanes != 0) {
    throw InvalidArgument("band = " + std::to_string(band) + " must be a multiple of 16 in [16, 256]");
  }
}

/// The matcher's state behind SgmMatcher's interface: the volumes and band bases of the last
/// match, reused while they are large enough, and the worker threads.
struct SgmMatcher::Impl {
  struct Stages {
    double cost = 0, aggregate = 0, select = 0, filter = 0;
  };
  explicit Impl(int threads) : pool_(std::make_unique<WorkerPool>(threads)) {}
  DisparityResult match(const SgmSettings& s, const cv::Mat& left, const cv::Mat& right);
  DisparityResult match_in_bands(const SgmSettings& s, const cv::Mat& left, const cv::Mat& right, const cv::Mat& bases);
  /// One level: costs, aggregation, winner-take-all and left-right check over disparities
  /// [dmin, dmin + dn), all of them (band 0) or the band of `band` from base_[pixel].
  cv::Mat match_level(const SgmSettings& s, const cv::Mat& gl, const cv::Mat& gr, int dmin, int dn, int band, int paths,
                      Stages& t);
  /// The volumes of at least `vol` entries each (kept while large enough).
  void reserve_volumes(std::size_t vol);
  /// The final filters and the result's figures.
  DisparityResult finish(const SgmSettings& s, cv::Mat disp, const Stages& st,
                         std::chrono::steady_clock::time_point t0) const;
  struct Free {
    void operator()(std::uint8_t* p) const noexcept { std::free(p); }
  };
  std::size_t capacity_ = 0;                   // entries of each volume below
  std::unique_ptr<std::uint8_t, Free> block_;  // the three volumes, in whole 2 MiB pages
  std::uint8_t* cost_ = nullptr;               // H x W x D
  std::uint16_t* sum_a_ = nullptr;             // H x W x D, forward pass
  std::uint16_t* sum_b_ = nullptr;             // H x W x D, backward pass
  std::vector<std::int16_t> base_;             // first disparity of each pixel's band
  std::unique_ptr<WorkerPool> pool_;           // settings.threads threads, started once
};

SgmMatcher::SgmMatcher(SgmSettings settings) : s_(settings), impl_(std::make_unique<Impl>(settings.threads)) {}

SgmMatcher::~SgmMatcher() = default;
SgmMatcher::SgmMatcher(SgmMatcher&&) noexcept = default;
SgmMatcher& SgmMatcher::operator=(SgmMatcher&&) noexcept = default;

bool SgmMatcher::uses_vector_popcount() { return hamming_kernel() == HammingKernel::kVpopcnt; }

bool SgmMatcher::uses_avx2() {
#if defined(__x86_64__) && defined(__GNUC__)
  return __builtin_cpu_supports("avx2");
#else
  return false;
#endif
}

cv::Mat SgmMatcher::Impl::match_level(const SgmSettings& s, const cv::Mat& gl, const cv::Mat& gr, int dmin, int dn,
                                      int band, int paths, Stages& t) {
  using Clock = std::chrono::steady_clock;
  const auto ms = [](Clock::time_point a, Clock::time_point b) {
    return std::chrono::duration<double, std::milli>(b - a).count();
  };
  const auto t0 = Clock::now();
  const int w = gl.cols;
  const int h = gl.rows;
  const std::size_t cells = static_cast<std::size_t>(w) * static_cast<std::size_t>(h);
  const bool banded = band > 0;
  const int span = padded_disparities(dn);  // the whole range, padded
  const int dp = banded ? band : span;      // entries per pixel in the volumes
  const int lanes = banded ? band : dn;     // of which real disparities
  const std::int16_t* base = banded ? base_.data() : nullptr;
  reserve_volumes(cells * static_cast<std::size_t>(dp));
  // Matching cost: Hamming distance of census codes (9x7 window), left x matches right x - d.
  // Each row's codes are computed where its costs are, into the thread's row buffers: no code
  // image is written to memory and read back.
  const cv::Mat padded_l = census_padded(gl), padded_r = census_padded(gr);
  pool_->chunks(h, [&](int r_start, int r_end) {
    std::vector<std::uint64_t> rev(static_cast<std::size_t>(w + dmin + span));
    std::vector<std::uint64_t> codes_l(static_cast<std::size_t>(w)), codes_r(static_cast<std::size_t>(w));
    for (int y = r_start; y < r_end; ++y) {
      const std::size_t row = static_cast<std::size_t>(y) * static_cast<std::size_t>(w);
      census_row(census_rows(padded_l, y).data(), w, codes_l.data());
      census_row(census_rows(padded_r, y).data(), w, codes_r.data());
      cost_row(codes_l.data(), codes_r.data(), w, dp, dmin, span, base != nullptr ? base + row : nullptr, rev.data(),
               cost_ + row * static_cast<std::size_t>(dp));
    }
  });
  const auto t1 = Clock::now();
  std::vector<Dir> fwd = {{1, 0}, {0, 1}};
  if (paths == 8) {
    fwd.push_back({1, 1});
    fwd.push_back({-1, 1});
  }
  // Backward sweep mirrors the directions.
  const std::vector<Dir>& bwd = fwd;
  // Winner takes all, subpixel parabola, uniqueness, left-right check.
  cv::Mat disp(h, w, CV_32F);
  SelectParams sp;
  sp.w = w;
  sp.lanes = lanes;
  sp.dp = dp;
  sp.span = span;
  sp.range = dn;
  sp.dmin = dmin;
  sp.max_total = paths * (kCensusW * kCensusH - 1 + s.p2);
  sp.reject_edges = s.reject_band_edges;
  sp.reject_ends = s.reject_range_ends;
  sp.uniqueness = s.uniqueness_percent;
  sp.lr_max_diff = s.lr_max_diff;
  sp.right_search = s.right_view == RightView::kSearch;
  // The forward sweep and the backward one, on two threads when there are two; each row is
  // selected by the sweep that finishes it second (RowHandoff), so the selection runs within the
  // sweeps. The stage times split the sweeps' time by the longer of the two threads' selections.
  RowHandoff handoff(sp, h, {sum_a_, sum_b_}, base, disp);
  std::array<double, 2> select_ms{};
  pool_->chunks(2, [&](int first, int last) {
    for (int i = first; i < last; ++i) {
      RowHandoff::Sweep hs(sp);
      handoff.start(i);
      try {
        sweep(cost_, handoff, hs, gl, w, h, dn, dp, base, i == 0 ? fwd : bwd, i == 0, s);
      } catch (...) {
        handoff.finish(i, hs);  // (the other sweep's rows)
        throw;
      }
      handoff.finish(i, hs);
      select_ms[static_cast<std::size_t>(i)] = hs.select_ms;
    }
  });
  const auto t2 = Clock::now();
  const double sweeps = ms(t1, t2), selecting = std::min(sweeps, std::max(select_ms[0], select_ms[1]));
  t.cost += ms(t0, t1);
  t.aggregate += sweeps - selecting;
  t.select += selecting;
  return disp;
}

namespace {

/// The pair's sizes and channels, and the settings for its size.
void check_pair(const SgmSettings& s, const cv::Mat& left, const cv::Mat& right) {
  if (left.empty() || right.empty()) throw InvalidArgument("stereo images must not be empty");
  if (left.size() != right.size()) {
    throw InvalidArgument("left image is " + std::to_string(left.cols) + "x" + std::to_string(left.rows) +
                          " but right image is " + std::to_string(right.cols) + "x" + std::to_string(right.rows));
  }
  if (left.channels() != right.channels()) {
    throw InvalidArgument("left and right images have different channel counts (" + std::to_string(left.channels()) +
                          " vs " + std::to_string(right.channels()) + ")");
  }
  s.validate(left.size());
}

}  // namespace

DisparityResult SgmMatcher::match(const cv::Mat& left, const cv::Mat& right) {
  check_pair(s_, left, right);
  return impl_->match(s_, left, right);
}

DisparityResult SgmMatcher::match_in_bands(const cv::Mat& left, const cv::Mat& right, const cv::Mat& bases) {
  check_pair(s_, left, right);
  return impl_->match_in_bands(s_, left, right, bases);
}

void SgmMatcher::Impl::reserve_volumes(std::size_t vol) {
  if (capacity_ >= vol) return;
  // Uninitialised (every entry is written before it is read), one block of whole 2 MiB pages
  // advised as huge pages: first-touching the volumes in 4 KiB pages costs more than matching
  // (100+ MB at full search; on a VM a 4 KiB fault costs about 10 us), and three separate
  // blocks would leave the unaligned ends of each in small pages (most of a small volume).
  constexpr std::size_t kHuge = std::size_t{2} << 20;
  const std::size_t cost_bytes = (vol + 63) / 64 * 64;
  const std::size_t sum_bytes = (vol * sizeof(std::uint16_t) + 63) / 64 * 64;
  const std::size_t total = (cost_bytes + 2 * sum_bytes + kHuge - 1) / kHuge * kHuge;
  block_.reset();
  block_.reset(static_cast<std::uint8_t*>(std::aligned_alloc(kHuge, total)));
  if (!block_) throw std::bad_alloc();
  advise_huge_pages(block_.get(), total);
  cost_ = block_.get();
  sum_a_ = reinterpret_cast<std::uint16_t*>(block_.get() + cost_bytes);
  sum_b_ = reinterpret_cast<std::uint16_t*>(block_.get() + cost_bytes + sum_bytes);
  capacity_ = vol;
}

DisparityResult SgmMatcher::Impl::match(const SgmSettings& s, const cv::Mat& left, const cv::Mat& right) {
  const auto t0 = std::chrono::steady_clock::now();
  const int dn = s.num_disparities;
  const int dmin = s.min_disparity;
  // The pyramid: level i is 1/2^i of the size and searches [dmin >> i, ceil((dmin + dn) / 2^i)).
  std::vector<cv::Mat> pl{to_gray(left, *pool_)}, pr{to_gray(right, *pool_)};
  const auto range_at = [&](int i) {
    const int lo = dmin >> i;
    const int hi = (dmin + dn + (1 << i) - 1) >> i;
    return std::pair{lo, hi - lo};
  };
  // Refine only where the band is narrower than the level's range, on levels the range fits.
  int top = 0;
  while (top < s.levels && range_at(top).second > s.band) {
    const cv::Mat& g = pl.back();
    const cv::Size half((g.cols + 1) / 2, (g.rows + 1) / 2);
    const auto [lo, n] = range_at(top + 1);
    if (lo + n >= half.width || half.height < kCensusH) break;
    pl.push_back(half_size(g, *pool_));
    pr.push_back(half_size(pr.back(), *pool_));
    ++top;
  }
  // The volumes once, for the level that needs most (the first call of a matcher otherwise
  // allocates and first-touches them once per level, the finest level's being the largest).
  std::size_t most = 0;
  for (int i = top; i >= 0; --i) {
    const int dp = i == top ? padded_disparities(range_at(i).second) : s.band;
    most = std::max(most, pl[static_cast<std::size_t>(i)].total() * static_cast<std::size_t>(dp));
  }
  reserve_volumes(most);
  Stages st;
  st.cost = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  cv::Mat disp;
  for (int i = top; i >= 0; --i) {
    auto [lo, n] = range_at(i);
    const auto li = static_cast<std::size_t>(i);
    int band = 0;  // the whole range
    const auto tb = std::chrono::steady_clock::now();
    if (i < top) {
      base_ = band_bases(disp, pl[li].size(), lo, n, s.band, pool_.get());
      band = s.band;
    } else if (top > 0 && padded_disparities(n) <= kBandVectors * kLanes && lo + padded_disparities(n) < pl[li].cols) {
      // The coarsest level's whole range, widened to whole vectors, as one band from 0: the
      // register kernels apply (the finer bands are clamped to the finer ranges).
      n = padded_disparities(n);
      band = n;
      base_.assign(pl[li].total(), 0);
    }
    st.cost += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - tb).count();
    const int paths = i == top && top > 0 && s.coarse_paths > 0 ? s.coarse_paths : s.paths;
    disp = match_level(s, pl[li], pr[li], lo, n, band, paths, st);
    if (i > 0) {
      // The coarse map that places the next level's bands: smoothed, holes filled.
      const auto tf = std::chrono::steady_clock::now();
      median3_valid(disp, *pool_);
      fill_invalid(disp);
      st.filter += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - tf).count();
    }
  }
  return finish(s, std::move(disp), st, t0);
}

DisparityResult SgmMatcher::Impl::match_in_bands(const SgmSettings& s, const cv::Mat& left, const cv::Mat& right,
                                                 const cv::Mat& bases) {
  const int hi = s.num_disparities - s.band;
  if (bases.type() != CV_16S || bases.size() != left.size()) {
    throw InvalidArgument("band bases must be a CV_16S map of the image size " + std::to_string(left.cols) + "x" +
                          std::to_string(left.rows));
  }
  if (hi < 0) {
    throw InvalidArgument("band = " + std::to_string(s.band) + " is wider than the disparity range " +
                          std::to_string(s.num_disparities));
  }
  double lo_v = 0, hi_v = 0;
  cv::minMaxLoc(bases, &lo_v, &hi_v);
  if (lo_v < 0 || hi_v > hi) {
    throw InvalidArgument("band bases must lie in [0, " + std::to_string(hi) + "]; found " + fmt_num(lo_v) + ".." +
                          fmt_num(hi_v));
  }
  const auto t0 = std::chrono::steady_clock::now();
  base_.resize(bases.total());
  for (int y = 0; y < bases.rows; ++y) {
    std::memcpy(base_.data() + static_cast<std::size_t>(y) * static_cast<std::size_t>(bases.cols),
                bases.ptr<std::int16_t>(y), static_cast<std::size_t>(bases.cols) * sizeof(std::int16_t));
  }
  Stages st;
  cv::Mat disp = match_level(s, to_gray(left, *pool_), to_gray(right, *pool_), s.min_disparity, s.num_disparities,
                             s.band, s.paths, st);
  return finish(s, std::move(disp), st, t0);
}

DisparityResult SgmMatcher::Impl::finish(const SgmSettings& s, cv::Mat disp, const Stages& st,
                                         std::chrono::steady_clock::time_point t0) const {
  using Clock = std::chrono::steady_clock;
  const float inf = std::numeric_limits<float>::infinity();
  const auto t3 = Clock::now();
  if (s.median == 3) {
    median3_valid(disp, *pool_);
  } else if (s.median > 0) {
    // Median over valid pixels only: invalid become -1 for the filter, then back to inf.
    const cv::Mat invalid = disp == inf;
    disp.setTo(-1.0f, invalid);
    cv::Mat med;
    cv::medianBlur(disp, med, s.median);
    med.copyTo(disp, ~invalid);
    disp.setTo(inf, invalid | (med < 0));
  }
  if (s.speckle_window > 0) {
    cv::Mat d16;
    disp.convertTo(d16, CV_16S, 16.0);
    d16.setTo(-16, disp == inf);
    cv::filterSpeckles(d16, -16, s.speckle_window, s.speckle_range * 16.0);
    disp.setTo(inf, d16 == -16);
  }
  if (s.fill) fill_invalid(disp);
  const auto t4 = Clock::now();
  DisparityResult out;
  out.valid_share = static_cast<double>(cv::countNonZero(disp != inf)) / static_cast<double>(disp.total());
  out.disparity = std::move(disp);
  out.cost_ms = st.cost;
  out.aggregate_ms = st.aggregate;
  out.select_ms = st.select;
  out.filter_ms = st.filter + std::chrono::duration<double, std::milli>(t4 - t3).count();
  out.compute_ms = std::chrono::duration<double, std::milli>(t4 - t0).count();
  return out;
}

}  // namespace nav4d::stereo
