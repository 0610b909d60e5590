/// @file
/// @brief The semi-global matcher's private stages (src/stereo/sgm/) one by one against their
/// scalar definitions (sgm_reference.hpp and the ones written here): census codes, the Hamming
/// cost volume of every kernel this CPU runs, the pyramid's halving, the selection of a row, and
/// the hand-off of rows from the two sweeps to the selection. Each test compares every element
/// and names the first that differs, so that a matcher that no longer equals the reference
/// (test_stereo's Matcher.EqualsThePlain*) points at its stage.
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <limits>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <random>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "nav4d/core/parallel.hpp"
#include "nav4d/stereo/sgm_matcher.hpp"
#include "sgm/census.hpp"
#include "sgm/cost.hpp"
#include "sgm/row_handoff.hpp"
#include "sgm/select.hpp"
#include "sgm/simd.hpp"
#include "sgm_reference.hpp"

namespace nav4d::test {
namespace {

using namespace nav4d::stereo;
using namespace nav4d::stereo::detail;
constexpr float kInf = std::numeric_limits<float>::infinity();

/// A random 8-bit image; with `levels` < 256 the values are a few gray levels apart, so that
/// neighbours are often equal (not darker: a census bit of 0).
cv::Mat random_image(int w, int h, int levels, std::mt19937& rng) {
  std::uniform_int_distribution<int> u(0, levels - 1);
  cv::Mat g(h, w, CV_8U);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) g.at<std::uint8_t>(y, x) = static_cast<std::uint8_t>(u(rng) * 255 / (levels - 1));
  }
  return g;
}

std::string hex(std::uint64_t v) {
  std::ostringstream o;
  o << "0x" << std::hex << v;
  return o.str();
}

/// Two disparities equal as the matcher's output compares them: the same value, or both invalid.
bool same_disparity(float a, float b) { return a == b || (std::isinf(a) && std::isinf(b)); }

/// The census code of the plain order (reference_census: offset i of the window, row-major with
/// the centre skipped, in bit 61 - i) in census_row's order: offset i in byte i / 8 of the code,
/// at bit n - 1 - i % 8 of it, n being the byte's comparisons (8, and 6 in the last byte).
std::uint64_t in_code_order(std::uint64_t plain) {
  constexpr int n = kCensusW * kCensusH - 1;
  std::uint64_t code = 0;
  for (int i = 0; i < n; ++i) {
    const int byte = i / 8, bits = std::min(8, n - 8 * byte);
    code |= ((plain >> (n - 1 - i)) & 1u) << (8 * byte + bits - 1 - i % 8);
  }
  return code;
}

/// census_row over every row of `g`, row-major.
std::vector<std::uint64_t> census_of(const cv::Mat& g) {
  const cv::Mat padded = census_padded(g);
  std::vector<std::uint64_t> codes(g.total());
  for (int y = 0; y < g.rows; ++y) {
    census_row(census_rows(padded, y).data(), g.cols,
               codes.data() + static_cast<std::size_t>(y) * static_cast<std::size_t>(g.cols));
  }
  return codes;
}

TEST(SgmStages, CensusEqualsThePerPixelDefinition) {
  // Widths with whole blocks of 32 pixels, with a last block overlapping the one before, and
  // narrower than a block (the scalar path only); images lower than the window (the border
  // replicated on both sides); random textures and few gray levels (equal neighbours).
  std::mt19937 rng(11);
  struct Case {
    int w, h, levels;
  };
  for (const Case c : {Case{64, 9, 256}, Case{77, 23, 256}, Case{77, 23, 3}, Case{31, 5, 256}, Case{13, 2, 4},
                       Case{1, 1, 256}, Case{33, 12, 2}}) {
    SCOPED_TRACE(::testing::Message() << c.w << "x" << c.h << ", " << c.levels << " gray levels");
    const cv::Mat g = random_image(c.w, c.h, c.levels, rng);
    const std::vector<std::uint64_t> ours = census_of(g), plain = reference_census(g);
    for (int y = 0; y < c.h; ++y) {
      for (int x = 0; x < c.w; ++x) {
        const auto i = static_cast<std::size_t>(y * c.w + x);
        const std::uint64_t want = in_code_order(plain[i]);
        ASSERT_EQ(ours[i], want) << "first differing census code at x " << x << ", y " << y << ": " << hex(ours[i])
                                 << " instead of " << hex(want);
      }
    }
  }
}

TEST(SgmStages, CensusCodesAreNotVacuous) {
  // The bit order itself: a pixel brighter than all its neighbours has every one of its 62 bits
  // set, and a single darker neighbour sets the bit its offset has in census_row's order.
  cv::Mat g(7, 9, CV_8U, cv::Scalar(100));
  g.at<std::uint8_t>(3, 4) = 200;
  EXPECT_EQ(census_of(g)[3 * 9 + 4], (std::uint64_t{1} << 62) - 1);
  g.at<std::uint8_t>(3, 4) = 100;
  g.at<std::uint8_t>(0, 1) = 50;  // offset 1 of the centre (4, 3): byte 0, bit 6
  EXPECT_EQ(census_of(g)[3 * 9 + 4], std::uint64_t{1} << 6);
  g.at<std::uint8_t>(0, 1) = 100;
  g.at<std::uint8_t>(6, 8) = 50;  // offset 61, the last: byte 7 of 6 comparisons, bit 0
  EXPECT_EQ(census_of(g)[3 * 9 + 4], std::uint64_t{1} << 56);
}

/// Runs Hamming kernel `k` on random codes and compares every entry of the cost volume with
/// popcount(cl[x] ^ cr[max(x - b - d - dmin, 0)]): the full range padded to whole vectors (the
/// entries beyond num_disparities included) and bands of one and more vectors, with the right
/// pixels left of the image taking the first column's code (the border).
void expect_costs_equal_popcounts(HammingKernel k) {
  if (!hamming_kernel_runs(k)) GTEST_SKIP() << "this CPU does not run this Hamming kernel";
  std::mt19937_64 rng(5);
  struct Case {
    int w, dn, dmin, band;  // band 0: the full range
  };
  for (const Case c : {Case{50, 16, 0, 0}, Case{50, 21, 3, 0}, Case{37, 37, 1, 0}, Case{70, 64, 0, 16},
                       Case{41, 40, 2, 32}, Case{90, 80, 5, 48}, Case{3, 2, 0, 0}}) {
    SCOPED_TRACE(::testing::Message() << "w " << c.w << " dn " << c.dn << " dmin " << c.dmin << " band " << c.band);
    const int w = c.w, span = padded_disparities(c.dn), dp = c.band > 0 ? c.band : span;
    std::vector<std::uint64_t> cl(static_cast<std::size_t>(w)), cr(cl.size());
    for (std::size_t i = 0; i < cl.size(); ++i) {
      // Codes of all 64 bits (the kernels count every bit), some equal to their match.
      cl[i] = rng();
      cr[i] = i % 7 == 0 ? cl[i] : rng();
    }
    std::vector<std::int16_t> bases;
    if (c.band > 0) {
      std::uniform_int_distribution<int> b(0, c.dn - c.band);
      for (int x = 0; x < w; ++x) bases.push_back(static_cast<std::int16_t>(x % 5 == 0 ? c.dn - c.band : b(rng)));
    }
    std::vector<std::uint64_t> rev(static_cast<std::size_t>(w + c.dmin + span));
    std::vector<std::uint8_t> out(static_cast<std::size_t>(w * dp), 0xEE);  // unwritten entries show
    cost_row(k, cl.data(), cr.data(), w, dp, c.dmin, span, bases.empty() ? nullptr : bases.data(), rev.data(),
             out.data());
    for (int x = 0; x < w; ++x) {
      const int b = bases.empty() ? 0 : bases[static_cast<std::size_t>(x)];
      for (int d = 0; d < dp; ++d) {
        const int xr = std::max(x - b - d - c.dmin, 0);
        const int want = std::popcount(cl[static_cast<std::size_t>(x)] ^ cr[static_cast<std::size_t>(xr)]);
        const int got = out[static_cast<std::size_t>(x * dp + d)];
        ASSERT_EQ(got, want) << "first differing cost at x " << x << ", entry " << d << " (disparity " << b + d + c.dmin
                             << (b + d >= c.dn ? ", beyond the range" : "")
                             << (x - b - d - c.dmin < 0 ? ", right pixel left of the image" : "") << ")";
      }
    }
  }
}

TEST(SgmStages, HammingCostsOfThePortableKernelEqualPopcounts) {
  expect_costs_equal_popcounts(HammingKernel::kPortable);
}
TEST(SgmStages, HammingCostsOfTheAvx2KernelEqualPopcounts) { expect_costs_equal_popcounts(HammingKernel::kAvx2); }
TEST(SgmStages, HammingCostsOfTheVpopcntKernelEqualPopcounts) { expect_costs_equal_popcounts(HammingKernel::kVpopcnt); }

TEST(SgmStages, HammingKernelOfTheMatcherIsOneThisCpuRuns) {
  EXPECT_TRUE(hamming_kernel_runs(hamming_kernel()));
  EXPECT_TRUE(hamming_kernel_runs(HammingKernel::kPortable));
}

TEST(SgmStages, GreyIsExactlyOpenCvsBgrToGray) {
  // Every value of each channel against the two others at random, BGR and BGRA, odd widths.
  std::mt19937 rng(5);
  WorkerPool pool(2);
  for (const int type : {CV_8UC3, CV_8UC4}) {
    cv::Mat img(67, 257, type);
    for (int y = 0; y < img.rows; ++y) {
      auto* p = img.ptr<std::uint8_t>(y);
      for (int x = 0; x < img.cols * img.channels(); ++x) {
        p[x] = static_cast<std::uint8_t>(x % img.channels() == y % 3 ? static_cast<unsigned>(x / img.channels()) % 256U
                                                                     : rng() % 256U);
      }
    }
    cv::Mat expected;
    cv::cvtColor(img, expected, type == CV_8UC3 ? cv::COLOR_BGR2GRAY : cv::COLOR_BGRA2GRAY);
    const cv::Mat grey = to_gray(img, pool);
    ASSERT_EQ(grey.type(), CV_8UC1);
    EXPECT_EQ(cv::norm(grey, expected, cv::NORM_INF), 0.0) << "channels " << img.channels();
  }
}

TEST(SgmStages, HalfSizeIsTheRounded2x2Mean) {
  // Even and odd sizes (an odd last row or column taken twice), on one thread and on two.
  std::mt19937 rng(2);
  for (const int threads : {1, 2}) {
    WorkerPool pool(threads);
    for (const cv::Size size : {cv::Size(40, 30), cv::Size(41, 31), cv::Size(1, 1), cv::Size(2, 7)}) {
      SCOPED_TRACE(::testing::Message() << size << ", " << threads << " threads");
      const cv::Mat g = random_image(size.width, size.height, 256, rng);
      const cv::Mat half = half_size(g, pool);
      ASSERT_EQ(half.size(), cv::Size((size.width + 1) / 2, (size.height + 1) / 2));
      for (int y = 0; y < half.rows; ++y) {
        for (int x = 0; x < half.cols; ++x) {
          int sum = 0;
          for (int dy = 0; dy < 2; ++dy) {
            for (int dx = 0; dx < 2; ++dx) {
              sum += g.at<std::uint8_t>(std::min(2 * y + dy, g.rows - 1), std::min(2 * x + dx, g.cols - 1));
            }
          }
          ASSERT_EQ(static_cast<int>(half.at<std::uint8_t>(y, x)), (sum + 2) / 4)
              << "first differing pixel at x " << x << ", y " << y;
        }
      }
    }
  }
}

/// One row's summed path costs as the sweeps leave them: `a` and `b` (the forward and backward
/// sweeps), dp entries per pixel, entry k of pixel x for the disparity index bases[x] + k (0
/// without bands), the entries beyond `lanes` padding with arbitrary values.
struct RowSums {
  SelectParams p;
  std::vector<std::uint16_t> a, b;
  std::vector<std::int16_t> bases;  // empty: the full range
};

/// The matcher's selection parameters for w pixels, dn disparities from dmin, a band (0: the full
/// range), and totals up to max_total.
SelectParams select_params(const SgmSettings& s, int w, int max_total) {
  SelectParams p;
  const bool banded = s.band > 0;
  p.w = w;
  p.span = padded_disparities(s.num_disparities);
  p.dp = banded ? s.band : p.span;
  p.lanes = banded ? s.band : s.num_disparities;
  p.range = s.num_disparities;
  p.dmin = s.min_disparity;
  p.max_total = max_total;
  p.reject_edges = s.reject_band_edges;
  p.reject_ends = s.reject_range_ends;
  p.uniqueness = s.uniqueness_percent;
  p.lr_max_diff = s.lr_max_diff;
  p.right_search = s.right_view == RightView::kSearch;
  return p;
}

/// Random sums of up to `max_sum` per sweep (small: many ties).
RowSums random_sums(const SgmSettings& s, int w, int max_sum, std::mt19937& rng) {
  RowSums r;
  r.p = select_params(s, w, 2 * max_sum);
  std::uniform_int_distribution<int> u(0, max_sum);
  const auto n = static_cast<std::size_t>(w * r.p.dp);
  for (std::size_t i = 0; i < n; ++i) {
    r.a.push_back(static_cast<std::uint16_t>(u(rng)));
    r.b.push_back(static_cast<std::uint16_t>(u(rng)));
  }
  if (s.band > 0) {
    std::uniform_int_distribution<int> b(0, s.num_disparities - s.band);
    for (int x = 0; x < w; ++x) {
      r.bases.push_back(static_cast<std::int16_t>(x % 9 == 0 ? 0 : x % 9 == 1 ? s.num_disparities - s.band : b(rng)));
    }
  }
  return r;
}

/// select_row on the sums, and the plain definition (reference_select_row) on the same totals.
std::pair<std::vector<float>, std::vector<float>> select_both(const SgmSettings& s, const RowSums& r) {
  const int w = r.p.w, dp = r.p.dp;
  const std::int16_t* bases = r.bases.empty() ? nullptr : r.bases.data();
  std::vector<float> ours(static_cast<std::size_t>(w), std::nanf("")), plain(ours.size());
  SelectScratch scratch(r.p);
  select_row(r.p, r.a.data(), r.b.data(), bases, ours.data(), scratch);
  const auto base = [&](int x) { return bases != nullptr ? bases[x] : 0; };
  const auto searched = [&](int x, int d) { return d >= base(x) && d < base(x) + r.p.lanes; };
  const auto total = [&](int x, int d) {
    const auto i = static_cast<std::size_t>(x * dp + d - base(x));
    return r.a[i] + r.b[i];
  };
  reference_select_row(s, w, total, searched, bases, plain.data());
  return {ours, plain};
}

/// The first pixel where the selections differ, with its totals, or "" where none does.
std::string first_difference(const RowSums& r, const std::vector<float>& ours, const std::vector<float>& plain) {
  for (std::size_t x = 0; x < ours.size(); ++x) {
    if (same_disparity(ours[x], plain[x])) continue;
    std::ostringstream o;
    o << "first differing pixel x " << x << ": " << ours[x] << " instead of " << plain[x] << "; band base "
      << (r.bases.empty() ? 0 : r.bases[x]) << ", totals";
    for (int k = 0; k < r.p.lanes; ++k) {
      const auto i = x * static_cast<std::size_t>(r.p.dp) + static_cast<std::size_t>(k);
      o << ' ' << r.a[i] + r.b[i];
    }
    return o.str();
  }
  return "";
}

TEST(SgmStages, SelectionOfAHandMadeRowIsTheWrittenOutResult) {
  // Six pixels, four disparities (one vector, 12 padding entries of 0 that must be ignored), the
  // left-right check off, uniqueness 10 %, winners at the range's last disparity rejected.
  SgmSettings s;
  s.num_disparities = 4;
  s.band = 0;  // the full range
  s.lr_max_diff = -1;
  s.uniqueness_percent = 10;
  s.reject_range_ends = true;
  RowSums r;
  r.p = select_params(s, 6, 100);
  const std::vector<std::vector<int>> totals = {
      {10, 4, 8, 20},  // minimum at 1, parabola (10 - 8) / 2 / (10 - 8 + 8): 1.1
      {5, 5, 9, 9},    // a tie: the first, 0; no parabola at an end of the range
      {9, 3, 3, 9},    // a tie at 1 and 2: 1, the parabola's vertex half way to 2: 1.5
      {7, 7, 7, 1},    // at the last disparity: rejected
      {2, 9, 9, 9},    // 0
      {4, 5, 4, 20},   // 4 at 0 and 2: not unique by 10 %
  };
  r.a.assign(static_cast<std::size_t>(6 * r.p.dp), 0);
  r.b = r.a;
  for (std::size_t x = 0; x < totals.size(); ++x) {
    for (std::size_t d = 0; d < 4; ++d) {
      r.a[x * 16 + d] = static_cast<std::uint16_t>(totals[x][d] - 1);
      r.b[x * 16 + d] = 1;
    }
  }
  const auto [ours, plain] = select_both(s, r);
  const std::vector<float> want = {1.0f + 0.5f * 2.0f / 10.0f, 0.0f, 1.5f, kInf, 0.0f, kInf};
  for (std::size_t x = 0; x < want.size(); ++x) {
    EXPECT_TRUE(same_disparity(ours[x], want[x])) << "pixel " << x << ": " << ours[x] << " instead of " << want[x];
    EXPECT_TRUE(same_disparity(plain[x], want[x])) << "the definition, pixel " << x << ": " << plain[x];
  }
}

TEST(SgmStages, SelectionEqualsThePlainDefinition) {
  // Random sums with many ties (the first minimum wins, in the left view and the right one) and
  // wide ones: one vector per pixel with small totals (the keyed path, 16 pixels at a time),
  // several vectors or totals of 4095 and more (the general path), uniqueness (the per-pixel
  // path); widths with and without a last partial block; bands with and without the rejection
  // of band edges; both right views, the check at tolerances 0 and 1 and off; a minimum
  // disparity; the range's ends kept and rejected.
  std::mt19937 rng(9);
  struct Case {
    int dn, dmin, band, uniqueness, lr, max_sum;
    RightView view;
    bool reject_edges, reject_ends;
  };
  int valid = 0, pixels = 0;
  for (const Case c : {
           Case{3, 0, 0, 0, 1, 20, RightView::kSearch, true, true},
           Case{3, 1, 0, 0, 0, 20, RightView::kFromLeft, true, true},
           Case{16, 0, 0, 0, 1, 20, RightView::kSearch, true, true},
           Case{16, 0, 0, 0, 1, 1000, RightView::kFromLeft, true, true},
           Case{11, 2, 0, 0, 0, 30, RightView::kSearch, true, false},
           Case{16, 3, 0, 0, -1, 3000, RightView::kSearch, true, true},
           Case{21, 1, 0, 0, 1, 40, RightView::kSearch, true, true},
           Case{37, 0, 0, 0, 1, 200, RightView::kFromLeft, true, false},
           Case{64, 4, 0, 0, 2, 8000, RightView::kSearch, true, true},
           Case{16, 0, 0, 15, 1, 300, RightView::kSearch, true, true},
           Case{33, 1, 0, 5, 1, 100, RightView::kFromLeft, true, true},
           Case{40, 0, 16, 0, 1, 30, RightView::kSearch, true, true},
           Case{40, 2, 16, 0, 1, 500, RightView::kFromLeft, false, true},
           Case{64, 0, 32, 0, 1, 100, RightView::kSearch, true, true},
           Case{80, 3, 48, 10, 1, 400, RightView::kSearch, true, false},
           Case{112, 0, 96, 0, 0, 2000, RightView::kFromLeft, true, true},
       }) {
    for (const int w : {5, 16, 37, 64, 93, 130}) {
      if (c.dmin + c.dn >= w) continue;  // the matcher's ranges are narrower than the image
      SgmSettings s;
      s.num_disparities = c.dn;
      s.min_disparity = c.dmin;
      s.band = c.band;
      s.uniqueness_percent = c.uniqueness;
      s.lr_max_diff = c.lr;
      s.right_view = c.view;
      s.reject_band_edges = c.reject_edges;
      s.reject_range_ends = c.reject_ends;
      SCOPED_TRACE(::testing::Message() << "w " << w << " dn " << c.dn << " dmin " << c.dmin << " band " << c.band
                                        << " uniqueness " << c.uniqueness << " lr " << c.lr << " sums up to "
                                        << c.max_sum << " view " << name_of(kRightViewNames, c.view) << " reject edges "
                                        << c.reject_edges << " ends " << c.reject_ends);
      for (int row = 0; row < 4; ++row) {
        const RowSums r = random_sums(s, w, row == 0 ? 1 : c.max_sum, rng);
        const auto [ours, plain] = select_both(s, r);
        const std::string diff = first_difference(r, ours, plain);
        ASSERT_TRUE(diff.empty()) << "row " << row << ": " << diff;
        for (const float d : plain) valid += std::isfinite(d) ? 1 : 0;
        pixels += w;
      }
    }
  }
  EXPECT_GT(valid, pixels / 10);  // the comparison is not vacuous
}

/// The two sweeps of a level handing their rows to the selection as the matcher's sweeps do:
/// sweep 0 writes the rows of `a` top down, sweep 1 those of `b` bottom up, each where begin_row
/// says; on one thread in turn or on two at once (with pauses, so that the sweeps overtake each
/// other), `rounds` times. Every row of the result must be select_row's of the two volumes.
void expect_handoff_selects_every_row(int threads, int rounds) {
  SgmSettings s;
  s.num_disparities = 21;
  s.min_disparity = 1;
  const int w = 45, h = 37;
  std::mt19937 rng(4);
  SelectParams p = select_params(s, w, 2 * 500);
  const auto row_entries = static_cast<std::size_t>(w * p.dp);
  std::vector<std::uint16_t> a, b;
  std::uniform_int_distribution<int> u(0, 500);
  for (std::size_t i = 0; i < row_entries * static_cast<std::size_t>(h); ++i) {
    a.push_back(static_cast<std::uint16_t>(u(rng)));
    b.push_back(static_cast<std::uint16_t>(u(rng)));
  }
  cv::Mat want(h, w, CV_32F);
  SelectScratch scratch(p);
  for (int y = 0; y < h; ++y) {
    const std::size_t o = static_cast<std::size_t>(y) * row_entries;
    select_row(p, a.data() + o, b.data() + o, nullptr, want.ptr<float>(y), scratch);
  }
  for (int round = 0; round < rounds; ++round) {
    // The volumes with stale contents; the result unset (NaN, which the selection never gives).
    std::vector<std::uint16_t> volume_a(row_entries * static_cast<std::size_t>(h), 0xABCD), volume_b = volume_a;
    cv::Mat disp(h, w, CV_32F, cv::Scalar(std::nanf("")));
    RowHandoff handoff(p, h, {volume_a.data(), volume_b.data()}, nullptr, disp);
    // Rounds where only sweep 1 pauses (sweep 0 ends first and selects behind it), only sweep 0
    // does, or both.
    const auto run = [&](int i, unsigned seed) {
      std::mt19937 pause(seed);
      const bool pauses = threads > 1 && (round % 3 == 2 || round % 3 == 1 - i);
      RowHandoff::Sweep hs(p);
      handoff.start(i);
      for (int k = 0; k < h; ++k) {
        const int y = i == 0 ? k : h - 1 - k;
        std::uint16_t* dst = handoff.begin_row(i, y, hs);
        const std::uint16_t* src = (i == 0 ? a : b).data() + static_cast<std::size_t>(y) * row_entries;
        std::copy(src, src + row_entries, dst);
        if (pauses && pause() % 4 == 0) std::this_thread::sleep_for(std::chrono::microseconds(pause() % 200));
        handoff.end_row(i, y, k + 1, hs);
      }
      handoff.finish(i, hs);
    };
    if (threads == 1) {
      run(0, 0);
      run(1, 0);
    } else {
      std::thread other([&] { run(1, static_cast<unsigned>(2 * round + 1)); });
      run(0, static_cast<unsigned>(2 * round));
      other.join();
    }
    for (int y = 0; y < h; ++y) {
      for (int x = 0; x < w; ++x) {
        const float got = disp.at<float>(y, x), expected = want.at<float>(y, x);
        ASSERT_TRUE(same_disparity(got, expected))
            << "round " << round << ": first differing pixel x " << x << ", y " << y << ": " << got << " instead of "
            << expected << (std::isnan(got) ? " (the row was never selected)" : "");
      }
    }
  }
}

TEST(SgmStages, RowHandoffOnOneThreadSelectsEveryRowFromBothSweeps) { expect_handoff_selects_every_row(1, 1); }
TEST(SgmStages, RowHandoffOnTwoThreadsSelectsEveryRowFromBothSweeps) { expect_handoff_selects_every_row(2, 30); }

}  // namespace
}  // namespace nav4d::test
