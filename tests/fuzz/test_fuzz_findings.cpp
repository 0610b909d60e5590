/// @file
/// @brief The inputs libFuzzer found (scripts/fuzz.sh, fuzz/), kept as regression tests: each was a
/// crash, an uncaught exception or undefined behaviour, and must now be a clear refusal naming the
/// file and field (or a clean read).
#include <gtest/gtest.h>

#include "nav4d/core/error.hpp"
#include "nav4d/core/json_file.hpp"
#include "nav4d/io/camera_io.hpp"
#include "nav4d/io/indoor_io.hpp"
#include "nav4d/io/recording_io.hpp"
#include "nav4d/planning/scenario.hpp"
#include "nav4d/stereo/stereo_io.hpp"
#include "support/temp_dir.hpp"

namespace nav4d::test {
namespace {

// fuzz_floor_info, fuzz_magmap: a number beyond double's range was nlohmann's out_of_range, not
// the ParseError of a syntax error.
TEST(FuzzFindings, AJsonNumberOutOfRangeIsAParseError) {
  const auto d = fresh_dir();
  write_text(d / "floor_info.json", "{\"map_info\": {\"height\": 176.463804e4225}}");
  EXPECT_THROW((void)read_json(d / "floor_info.json"), ParseError);
  EXPECT_THROW((void)io::read_floor_info(d), ParseError);
  EXPECT_THROW((void)planning::parse_scenario("11E115111111", "input"), ParseError);
}

// fuzz_sensor_yaml: a map where a string belongs was yaml-cpp's TypedBadConversion; a resolution
// beyond int was undefined behaviour.
TEST(FuzzFindings, ASensorYamlOfTheWrongShapeIsAParseError) {
  const auto d = fresh_dir();
  write_text(d / "a.yaml", "camera_model: {a: 1}\nresolution: [752, 480]\n");
  EXPECT_THROW((void)io::read_camera_yaml(d / "a.yaml"), ParseError);
  write_text(d / "b.yaml", "resolution: [4.81111e13, 480]\nintrinsics: [1, 1, 1, 1]\n");
  try {
    (void)io::read_camera_yaml(d / "b.yaml");
    FAIL();
  } catch (const ParseError& e) {
    EXPECT_EQ(e.field(), "resolution");
  }
}

// fuzz_middlebury_calib: ndisp = 4.6e43 was converted to int (undefined behaviour).
TEST(FuzzFindings, ACalibNdispBeyondIntIsAParseError) {
  const auto d = fresh_dir();
  write_text(d / "calib.txt",
             "cam0=[3997.684 0 1176.728; 0 3997.684 1011.728; 0 0 1]\ncam1=[3997.684 0 1307.839; 0 3997.684 "
             "1011.728; 0 0 1]\ndoffs=131.111\nbaseline=193.001\nwidth=2964\nheight=1988\nndisp=4.55556e43\n");
  try {
    (void)stereo::read_middlebury_calib(d / "calib.txt");
    FAIL();
  } catch (const ParseError& e) {
    EXPECT_EQ(e.field(), "ndisp");
  }
}

// fuzz_asl_imu, fuzz_indoor_trace: stamps 5e18 ns apart overflowed the gap test (5 x median);
// an indoor stamp of 1.6e13 ms overflowed its conversion to ns.
TEST(FuzzFindings, StampsFarApartAreReadWithoutOverflow) {
  const auto d = fresh_dir();
  write_text(d / "mav0" / "imu0" / "data.csv",
             "#timestamp [ns],wx,wy,wz,ax,ay,az\n0,0,0,0,0,0,9.81\n1000000000,0,0,0,0,0,9.81\n"
             "2000000000,0,0,0,0,0,9.81\n6000000000000000000,0,0,0,0,0,9.81\n");
  const imu::Recording rec = io::read_asl(d);
  EXPECT_EQ(rec.imu.size(), 4U);
  EXPECT_EQ(rec.repairs.gaps, 1U);
  write_text(d / "trace.txt", "#\tstartTime:1\n16574149352225\tTYPE_ACCELEROMETER\t0\t0\t9.8\t3\n");
  try {
    (void)io::read_indoor_trace(d / "trace.txt");
    FAIL();
  } catch (const ParseError& e) {
    EXPECT_EQ(e.field(), "time");
  }
}

}  // namespace
}  // namespace nav4d::test
