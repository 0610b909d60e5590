/// @file
/// @brief TUM and trajectory4d.csv round trips and errors.
#include "nav4d/io/trajectory_io.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "nav4d/core/error.hpp"
#include "nav4d/io/csv_reader.hpp"
#include "support/temp_dir.hpp"

namespace nav4d::io {
namespace {

TEST(Tum, RoundTrip) {
  const auto d = test::fresh_dir();
  StampedTrajectory t;
  for (int i = 0; i < 5; ++i) {
    t.push_back({1'403'715'523'912'140'000LL + i * 5'000'000LL, Eigen::Vector3d(i, -i, 0.5 * i),
                 Eigen::Quaterniond(Eigen::AngleAxisd(0.1 * i, Eigen::Vector3d::UnitZ()))});
  }
  write_tum(d / "t.tum", t);
  const auto back = read_trajectory(d / "t.tum");
  ASSERT_EQ(back.size(), t.size());
  for (std::size_t i = 0; i < t.size(); ++i) {
    EXPECT_EQ(back[i].t_ns, t[i].t_ns);  // 9 decimals of seconds keep nanoseconds
    EXPECT_LT((back[i].p - t[i].p).norm(), 1e-6);
    EXPECT_LT(back[i].q.angularDistance(t[i].q), 1e-5);
  }
}

TEST(Tum, BadRowsNameFileAndLine) {
  const auto d = test::fresh_dir();
  test::write_text(d / "a.tum", "# c\n1.0 0 0 0 0 0 0 1\n2.0 0 0 0 0 0 1\n");
  EXPECT_THAT([&] { (void)read_trajectory(d / "a.tum"); },
              ::testing::ThrowsMessage<ParseError>(
                  ::testing::AllOf(::testing::HasSubstr("a.tum:3"), ::testing::HasSubstr("expected 8"))));
  test::write_text(d / "b.tum", "1.0 0 0 0 0 0 0 2\n");
  EXPECT_THAT([&] { (void)read_trajectory(d / "b.tum"); },
              ::testing::ThrowsMessage<ParseError>(::testing::HasSubstr("quaternion norm")));
  test::write_text(d / "c.tum", "2.0 0 0 0 0 0 0 1\n1.0 0 0 0 0 0 0 1\n");
  EXPECT_THROW((void)read_trajectory(d / "c.tum"), ParseError);
}

TEST(Trajectory4d, RoundTrip) {
  const auto d = test::fresh_dir();
  std::vector<imu::Pose4D> poses(3);
  for (int i = 0; i < 3; ++i) {
    auto& p = poses[static_cast<std::size_t>(i)];
    p.t_ns = 1'000'000'000LL * (i + 1);
    p.p = {0.1 * i, 0.2, 0.3};
    p.v = {0.5, 0, 0};
    p.speed = 0.5;
    p.gamma = 1.1547;
    p.tau = p.gamma;
    p.t_zeta = 0.1;
    p.zeta = i;
    p.angles = {0.1, 0.2, 0.3, 0.4, 0.5, 0.6};
    p.flags = imu::kFlagAtRest | imu::kFlagMagUsed;
  }
  write_trajectory4d(d / "t.csv", poses);
  const auto back = read_trajectory4d(d / "t.csv");
  ASSERT_EQ(back.size(), 3u);
  EXPECT_EQ(back[2].t_ns, poses[2].t_ns);
  EXPECT_NEAR(back[2].angles.phi_p, 0.6, 1e-9);
  EXPECT_EQ(back[1].flags, poses[1].flags);
}

TEST(TrajectoryWriter, WritesAsItGoesAndOnlyCommittedFilesAppear) {
  const auto d = test::fresh_dir();
  std::vector<imu::Pose4D> poses(20000);  // more than one 1 MiB block of rows
  for (std::size_t i = 0; i < poses.size(); ++i) {
    poses[i].t_ns = 1'000'000'000LL + static_cast<std::int64_t>(i) * 5'000'000LL;
    poses[i].p = {0.001 * static_cast<double>(i), -0.5, 1e6};
    poses[i].zeta = 1e9 * static_cast<double>(i);
    poses[i].flags = static_cast<std::uint32_t>(i % 7);
  }
  write_trajectory4d(d / "batch.csv", poses);
  write_tum(d / "batch.tum", poses);
  {
    TrajectoryWriter csv(d / "stream.csv", TrajectoryWriter::Format::kTrajectory4d);
    TrajectoryWriter tum(d / "stream.tum", TrajectoryWriter::Format::kTum);
    for (const auto& p : poses) {
      csv.add(p);
      tum.add(StampedPose{p.t_ns, p.p, p.q_world_body});
    }
    EXPECT_FALSE(std::filesystem::exists(d / "stream.csv")) << "no file under the name before commit";
    csv.commit();
    tum.commit();
  }
  EXPECT_EQ(test::read_text(d / "stream.csv"), test::read_text(d / "batch.csv"));
  EXPECT_EQ(test::read_text(d / "stream.tum"), test::read_text(d / "batch.tum"));
  {
    TrajectoryWriter abandoned(d / "abandoned.csv", TrajectoryWriter::Format::kTrajectory4d);
    for (const auto& p : poses) abandoned.add(p);
  }  // destroyed without commit (a run that failed): nothing is left
  for (const auto& e : std::filesystem::directory_iterator(d)) {
    EXPECT_EQ(e.path().string().find("abandoned"), std::string::npos) << e.path();
  }
  TrajectoryWriter tum_only(d / "x.csv", TrajectoryWriter::Format::kTrajectory4d);
  EXPECT_THROW(tum_only.add(StampedPose{}), InvalidArgument);
}

TEST(Trajectory4d, NumbersKeepSixDecimalsAndStampsStayExact) {
  const auto d = test::fresh_dir();
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> mag(-9.0, 9.0);
  std::vector<imu::Pose4D> poses(2000);
  for (std::size_t i = 0; i < poses.size(); ++i) {
    auto& p = poses[i];
    // Stamps before and after 1970 and values spanning 1e-9 .. 1e9 and beyond (the wide path).
    p.t_ns = (i % 2 ? 1 : -1) * static_cast<std::int64_t>(i) * 123'456'789LL;
    const double scale = std::pow(10.0, mag(rng));
    p.p = {mag(rng) * scale, -scale, 1e-7 * mag(rng)};
    p.zeta = i == 0 ? 3e15 : static_cast<double>(i) * 0.0000005;  // ties at the 7th decimal
    p.gamma = 1.0;
  }
  write_trajectory4d(d / "t.csv", poses);
  const auto back = read_trajectory4d(d / "t.csv");
  ASSERT_EQ(back.size(), poses.size());
  for (std::size_t i = 0; i < poses.size(); ++i) {
    SCOPED_TRACE(i);
    EXPECT_EQ(back[i].t_ns, poses[i].t_ns);
    for (int k = 0; k < 3; ++k) {
      EXPECT_LE(std::abs(back[i].p(k) - poses[i].p(k)), 5e-7 + 1e-15 * std::abs(poses[i].p(k)));
    }
    EXPECT_LE(std::abs(back[i].zeta - poses[i].zeta), 5e-7 + 1e-15 * std::abs(poses[i].zeta));
  }
}

TEST(LineReader, LinesAcrossBufferBlocksAndWithoutFinalNewline) {
  const auto d = test::fresh_dir();
  std::string text;
  std::vector<std::string> lines;
  for (int i = 0; text.size() < 3'500'000; ++i) {
    lines.push_back(std::to_string(i) + "," + std::string(static_cast<std::size_t>(i % 97), 'x'));
    text += lines.back() + (i % 5 == 0 ? "\r\n" : "\n");
    if (i % 11 == 0) text += "\n  \n";  // blank lines are skipped but counted
  }
  text += "last,line";  // no newline at the end
  lines.push_back("last,line");
  test::write_text(d / "big.csv", text);
  LineReader reader(d / "big.csv");
  EXPECT_EQ(reader.size_bytes(), text.size());
  std::string line;
  std::size_t n = 0;
  while (reader.next(line)) {
    ASSERT_LT(n, lines.size());
    ASSERT_EQ(line, lines[n]);
    ++n;
  }
  EXPECT_EQ(n, lines.size());
  EXPECT_GT(reader.line_number(), lines.size());
}

}  // namespace
}  // namespace nav4d::io
