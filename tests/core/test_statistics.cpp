/// @file
/// @brief The medians.
#include "nav4d/core/statistics.hpp"

#include <gtest/gtest.h>

namespace nav4d {
namespace {

TEST(Median, OddEvenAndEmpty) {
  EXPECT_EQ(median(std::vector<double>{3, 1, 2}), 2.0);
  EXPECT_EQ(median(std::vector<double>{4, 1, 3, 2}), 2.5);  // the mean of the two middles
  EXPECT_EQ(median(std::vector<int>{7}), 7.0);
  EXPECT_FALSE(median(std::vector<double>{}).has_value());
}

TEST(Median, TheUpperMedianIsAMemberOfTheSample) {
  EXPECT_EQ(upper_median(std::vector<double>{4, 1, 3, 2}), 3.0);
  EXPECT_EQ(upper_median(std::vector<float>{5.f, 1.f, 9.f}), 5.0);
  EXPECT_FALSE(upper_median(std::vector<double>{}).has_value());
  std::vector<double> v{9, 8, 7, 6, 5};
  EXPECT_EQ(upper_median_inplace(v), 7.0);
  EXPECT_EQ(v[2], 7.0);  // reordered around the median
}

}  // namespace
}  // namespace nav4d
