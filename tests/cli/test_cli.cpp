/// @file
/// @brief Black-box tests of the nav4d command as a user calls it.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "cli_runner.hpp"

namespace nav4d::test {
namespace {

using ::testing::HasSubstr;

TEST(Cli, HelpAndVersion) {
  const auto help = run_cli("--help");
  EXPECT_EQ(help.exit_code, 0);
  EXPECT_THAT(help.out, HasSubstr("nav4d"));
  const auto version = run_cli("--version");
  EXPECT_EQ(version.exit_code, 0);
  EXPECT_THAT(version.out, HasSubstr("nav4d 0."));
}

TEST(Cli, UnknownOptionIsUsageError) {
  const auto r = run_cli("--no-such-flag");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("no-such-flag"));
}

}  // namespace
}  // namespace nav4d::test
