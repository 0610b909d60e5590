/// @file
/// @brief Checked parsing.
#include "nav4d/core/parse.hpp"

#include <gtest/gtest.h>

#include <limits>

#include "nav4d/core/format.hpp"

namespace nav4d {
namespace {

TEST(ParseDouble, AcceptsOnlyFullFiniteNumbers) {
  EXPECT_EQ(parse_double(" 1.5 "), 1.5);
  EXPECT_EQ(parse_double("+2e-3"), 2e-3);
  EXPECT_EQ(parse_double("-7"), -7.0);
  EXPECT_FALSE(parse_double(""));
  EXPECT_FALSE(parse_double("1.5x"));
  EXPECT_FALSE(parse_double("abc"));
  EXPECT_FALSE(parse_double("nan"));
  EXPECT_FALSE(parse_double("inf"));
  EXPECT_FALSE(parse_double("1e999"));
}

TEST(FmtNum, ShortestRoundTripAndFixedDecimalsWithoutTrailingZeros) {
  EXPECT_EQ(fmt_num(130.0), "130");
  EXPECT_EQ(fmt_num(0.1), "0.1");
  EXPECT_EQ(parse_double(fmt_num(0.2048000000000001)), 0.2048000000000001);
  EXPECT_EQ(fmt_num(0.2048000000000001, 3), "0.205");
  EXPECT_EQ(fmt_num(130.0, 3), "130");
  EXPECT_EQ(fmt_num(0.25, 1), "0.2");  // round half to even, as printf
  EXPECT_EQ(fmt_num(-0.0004, 3), "0");
  EXPECT_EQ(fmt_num(std::numeric_limits<double>::infinity(), 3), "inf");
  EXPECT_EQ(fmt_num(std::numeric_limits<double>::quiet_NaN(), 3), "nan");
  EXPECT_EQ(fmt_num(std::numeric_limits<double>::max(), 2).size(), 309U);
}

TEST(ParseInt64, AcceptsOnlyIntegers) {
  EXPECT_EQ(parse_int64("1403715523912140000"), 1403715523912140000LL);
  EXPECT_FALSE(parse_int64("1.5"));
  EXPECT_FALSE(parse_int64("99999999999999999999"));
}

TEST(Split, KeepsEmptyFieldsAndWhitespaceVariant) {
  EXPECT_EQ(split("a,,b", ',').size(), 3u);
  EXPECT_EQ(split_whitespace("  a \t b  c ").size(), 3u);
  EXPECT_EQ(to_lower("ENU"), "enu");
}

}  // namespace
}  // namespace nav4d
