/// @file
/// @brief Large-buffer helpers: reservation and huge-page advice never change contents.
#include "nav4d/core/memory.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <numeric>
#include <vector>

namespace nav4d {
namespace {

TEST(Memory, ReserveLargeKeepsContentsAndGrowsOnlyWhenNeeded) {
  std::vector<std::uint32_t> v(1000);
  std::iota(v.begin(), v.end(), 0u);
  reserve_large(v, 3'000'000);  // 12 MB: whole huge pages inside
  ASSERT_GE(v.capacity(), 3'000'000u);
  for (std::uint32_t i = 0; i < 1000; ++i) ASSERT_EQ(v[i], i);
  const auto* data = v.data();
  reserve_large(v, 10);  // already large enough: no reallocation
  EXPECT_EQ(v.data(), data);
  v.resize(3'000'000, 7u);
  EXPECT_EQ(v.back(), 7u);
}

TEST(Memory, AdviceAcceptsAnyRange) {
  advise_huge_pages(nullptr, 0);
  advise_huge_pages(nullptr, 1u << 30);  // a null buffer: nothing to advise
  std::vector<char> small(100, 'a');
  advise_huge_pages(small.data(), small.size());  // smaller than a huge page: nothing to do
  EXPECT_EQ(small[99], 'a');
  keep_freed_memory();
  std::vector<double> big(5'000'000, 1.5);
  EXPECT_EQ(big[4'999'999], 1.5);
}

}  // namespace
}  // namespace nav4d
