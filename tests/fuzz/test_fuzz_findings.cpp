/// @file
/// @brief The inputs libFuzzer found (scripts/fuzz.sh, fuzz/), kept as regression tests: each was a
/// crash, an uncaught exception or undefined behaviour, and must now be a clear refusal naming the
/// file and field (or a clean read).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstddef>
#include <span>
#include <vector>

#include "nav4d/core/error.hpp"
#include "nav4d/core/json_file.hpp"
#include "nav4d/io/camera_io.hpp"
#include "nav4d/io/indoor_io.hpp"
#include "nav4d/io/recording_io.hpp"
#include "nav4d/planning/scenario.hpp"
#include "nav4d/stereo/stereo_io.hpp"
#include "support/broad_file.hpp"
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

// fuzz_sensor_yaml (once it read the IMU's sensor.yaml too): a file whose top level is a scalar
// made yaml-cpp's look-up of gyroscope_noise_density throw InvalidNode out of read_asl.
TEST(FuzzFindings, AnImuSensorYamlThatIsNoMapIsAParseError) {
  const auto d = fresh_dir();
  write_text(d / "mav0" / "imu0" / "data.csv",
             "#timestamp [ns],w_RS_S_x [rad s^-1],w_RS_S_y [rad s^-1],w_RS_S_z [rad s^-1],a_RS_S_x [m s^-2],"
             "a_RS_S_y [m s^-2],a_RS_S_z [m s^-2]\n1000000000,0,0,0,0,0,9.81\n1005000000,0,0,0,0,0,9.81\n"
             "1010000000,0,0,0,0,0,9.81\n");
  for (const char* text :
       {"sensor:ty p_ecamera\ncomment:' a made-up pisnhoensole rc", "just a scalar", "- 1\n- 2\n", "T_BS: 3\n"}) {
    write_text(d / "mav0" / "imu0" / "sensor.yaml", text);
    try {
      (void)io::read_asl(d);
      ADD_FAILURE() << "read: " << text;
    } catch (const ParseError& e) {
      EXPECT_THAT(e.what(), ::testing::HasSubstr("sensor.yaml")) << text;
    }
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

/// The ParseError read_broad throws for the bytes (the harness's way in) and for the file.
ParseError broad_error(const std::filesystem::path& file) {
  const std::vector<std::byte> bytes = file_bytes(file);
  try {
    (void)io::read_broad(std::span(bytes), file.filename().string());
  } catch (const ParseError& e) {
    EXPECT_THROW((void)io::read_broad(file), ParseError);
    return e;
  }
  ADD_FAILURE() << "no ParseError for " << file;
  return {file.string(), 0, "", "none"};
}

// fuzz_broad_hdf5: a corrupt row count (2^60) was allocated as it stood (std::length_error or
// bad_alloc, not a nav4d error), and libhdf5 read past the end of a compact dataset's bytes. Here
// by the API: extents the file holds no data for.
TEST(FuzzFindings, ABroadDatasetLargerThanItsStorageIsAParseError) {
  const auto d = fresh_dir();
  {
    const H5Out f(d / "huge.hdf5");
    write_broad_datasets(f.id(), 16, {"imu_gyr"});
    h5_dataset(f.id(), "imu_gyr", H5T_IEEE_F64LE, {hsize_t{1} << 40, 3}, nullptr, H5T_NATIVE_DOUBLE, {1024, 3}, true);
  }
  const ParseError huge = broad_error(d / "huge.hdf5");
  EXPECT_EQ(huge.field(), "imu_gyr");
  EXPECT_THAT(huge.what(), ::testing::HasSubstr("declares 1099511627776 x 3 values of 8 bytes, but the file holds 0"));
  {
    const H5Out f(d / "unwritten.hdf5");
    write_broad_datasets(f.id(), 16, {"imu_acc"});
    h5_dataset(f.id(), "imu_acc", H5T_IEEE_F64LE, {16, 3}, nullptr, H5T_NATIVE_DOUBLE);  // contiguous, no data
  }
  EXPECT_EQ(broad_error(d / "unwritten.hdf5").field(), "imu_acc");
}

// fuzz_broad_hdf5: a chunk whose filter mask says "stored raw" in fewer bytes than its shape
// (libhdf5 copied the shape's bytes out of it: a heap over-read). Here by a direct chunk write.
TEST(FuzzFindings, ABroadChunkStoredSmallerThanItsShapeIsAParseError) {
  const auto d = fresh_dir();
  {
    const H5Out f(d / "short-chunk.hdf5");
    write_broad_datasets(f.id(), 16, {"imu_mag"});
    const hid_t ds =
        h5_dataset_open(f.id(), "imu_mag", H5T_IEEE_F64LE, {16, 3}, nullptr, H5T_NATIVE_DOUBLE, {16, 3}, true);
    const std::vector<unsigned char> part(100, 0);
    const std::array<hsize_t, 2> origin{0, 0};
    H5Dwrite_chunk(ds, H5P_DEFAULT, 1U /* deflate skipped */, origin.data(), part.size(), part.data());
    H5Dclose(ds);
  }
  const ParseError e = broad_error(d / "short-chunk.hdf5");
  EXPECT_EQ(e.field(), "imu_mag");
  EXPECT_THAT(e.what(), ::testing::HasSubstr("chunk 0 is stored in 100 bytes uncompressed for 384 bytes"));
}

// fuzz_broad_hdf5: chunks of 8 x 6553603 for a dataset of 16 x 3 (libhdf5 read out of bounds).
// libhdf5 does not write such a file: this one is patched in its layout message.
TEST(FuzzFindings, ABroadChunkBeyondTheDatasetIsAParseError) {
  const auto d = fresh_dir();
  {
    const H5Out f(d / "trial.hdf5");
    write_broad_datasets(f.id(), 16, {"imu_gyr"});
    const std::vector<double> v(16 * 3, 0.1);
    h5_dataset(f.id(), "imu_gyr", H5T_IEEE_F64LE, {16, 3}, v.data(), H5T_NATIVE_DOUBLE, {8, 3}, true);
  }
  std::vector<std::byte> bytes = file_bytes(d / "trial.hdf5");
  // The chunk's shape as the layout message holds it: 4-byte extents 8, 3, then the element's 8.
  const std::array<std::byte, 12> shape{std::byte{8}, {}, {}, {}, std::byte{3}, {}, {}, {}, std::byte{8}, {}, {}, {}};
  const auto at = std::search(bytes.begin(), bytes.end(), shape.begin(), shape.end());
  ASSERT_NE(at, bytes.end());
  ASSERT_EQ(std::search(at + 1, bytes.end(), shape.begin(), shape.end()), bytes.end());
  at[6] = std::byte{0x64};  // 3 -> 6553603
  write_text(d / "wide-chunks.hdf5", std::string(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
  const ParseError e = broad_error(d / "wide-chunks.hdf5");
  EXPECT_EQ(e.field(), "imu_gyr");
  EXPECT_THAT(e.what(), ::testing::HasSubstr("chunks of 6553603 along axis 1 exceed the dataset's 3"));
}

// fuzz_broad_hdf5: a float type of 1544 bytes (a corrupt element size) over a chunk that
// decompressed to 512 bytes: libhdf5 copied 16 x 4 x 1544 bytes out of it. Numbers have at most 8
// bytes (BROAD's are float64); here the type is made by the API.
TEST(FuzzFindings, ABroadDatasetOfHugeElementsIsAParseError) {
  const auto d = fresh_dir();
  {
    const H5Out f(d / "wide-floats.hdf5");
    write_broad_datasets(f.id(), 16, {"opt_quat"});
    const hid_t wide = H5Tcopy(H5T_IEEE_F64LE);
    H5Tset_size(wide, 1544);
    h5_dataset(f.id(), "opt_quat", wide, {16, 4}, nullptr, wide, {16, 4}, true);
    H5Tclose(wide);
  }
  const ParseError e = broad_error(d / "wide-floats.hdf5");
  EXPECT_EQ(e.field(), "opt_quat");
  EXPECT_THAT(e.what(), ::testing::HasSubstr("expected numbers (float64), got floats of 1544 bytes"));
}

}  // namespace
}  // namespace nav4d::test
