/// @file
/// @brief libFuzzer harness: a Kalibr/ASL sensor.yaml, as a camera's (io::read_camera_yaml) and as
/// an IMU's beside a valid imu0/data.csv (io::read_asl: noise densities and T_BS).
#include <fstream>

#include "fuzz_input.hpp"
#include "nav4d/core/error.hpp"
#include "nav4d/io/camera_io.hpp"
#include "nav4d/io/recording_io.hpp"

using nav4d::fuzz::as_file;

namespace {

void read_yaml(const std::uint8_t* data, std::size_t size) {
  try {
    (void)nav4d::io::read_camera_yaml(as_file(data, size, "sensor.yaml"));
  } catch (const nav4d::Error&) {
  }
  const auto yaml = as_file(data, size, "asl/mav0/imu0/sensor.yaml");
  static const bool rows_written = [&] {
    std::ofstream(yaml.parent_path() / "data.csv")
        << "#timestamp [ns],w_RS_S_x [rad s^-1],w_RS_S_y [rad s^-1],w_RS_S_z [rad s^-1],"
           "a_RS_S_x [m s^-2],a_RS_S_y [m s^-2],a_RS_S_z [m s^-2]\n"
           "1000000000,0.001,0,0,0,0,9.81\n1005000000,0.001,0,0,0,0,9.81\n1010000000,0.001,0,0,0,0,9.81\n";
    return true;
  }();
  (void)rows_written;
  (void)nav4d::io::read_asl(yaml.parent_path().parent_path().parent_path());
}

}  // namespace

NAV4D_FUZZ_TARGET(read_yaml(data, size))
