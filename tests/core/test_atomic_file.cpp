/// @file
/// @brief Atomic writes leave nothing half written.
#include "nav4d/core/atomic_file.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "nav4d/core/error.hpp"

namespace nav4d {
namespace {

std::filesystem::path temp_dir(const std::string& name) {
  auto d = std::filesystem::temp_directory_path() / ("nav4d_test_" + name);
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

TEST(AtomicFile, WritesAndReplaces) {
  const auto d = temp_dir("atomic1");
  write_file_atomically(d / "a.txt", [](std::ostream& os) { os << "one"; });
  EXPECT_EQ(slurp(d / "a.txt"), "one");
  write_file_atomically(d / "a.txt", [](std::ostream& os) { os << "two"; });
  EXPECT_EQ(slurp(d / "a.txt"), "two");
}

TEST(AtomicFile, FailureLeavesOldContentAndNoTemporary) {
  const auto d = temp_dir("atomic2");
  write_file_atomically(d / "a.txt", [](std::ostream& os) { os << "keep"; });
  EXPECT_THROW(write_file_atomically(d / "a.txt",
                                     [](std::ostream& os) {
                                       os << "half";
                                       throw IoError("boom");
                                     }),
               IoError);
  EXPECT_EQ(slurp(d / "a.txt"), "keep");
  int n = 0;
  for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(d)) ++n;
  EXPECT_EQ(n, 1);
}

TEST(AtomicFile, UnwritableFolderIsAnIoError) {
  EXPECT_THROW(write_file_atomically("/nonexistent-nav4d/x.txt", [](std::ostream&) {}), IoError);
  const auto d = temp_dir("atomic3");
  write_file_atomically(d / "file", [](std::ostream& os) { os << "x"; });
  EXPECT_THROW(ensure_directory(d / "file"), IoError);
}

}  // namespace
}  // namespace nav4d
