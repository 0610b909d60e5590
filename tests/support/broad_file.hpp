/// @file
/// @brief Small BROAD-like HDF5 trials written with libhdf5 for the tests (tests link hdf5::hdf5):
/// the layout of BROAD's files (docs/formats.md), a few samples, and the pieces to build odd ones.
#pragma once

#include <hdf5.h>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <set>
#include <string>
#include <vector>

namespace nav4d::test {

/// An HDF5 file created (truncated) at `path`, closed on scope exit.
class H5Out {
 public:
  explicit H5Out(const std::filesystem::path& path)
      : id_(H5Fcreate(path.string().c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT)) {}
  ~H5Out() {
    if (id_ >= 0) H5Fclose(id_);
  }
  H5Out(const H5Out&) = delete;
  H5Out& operator=(const H5Out&) = delete;
  [[nodiscard]] hid_t id() const { return id_; }

 private:
  hid_t id_;
};

/// A float64 root attribute: a scalar for one value, else a 1-D array.
inline void h5_attribute(hid_t file, const char* name, const std::vector<double>& values) {
  const hsize_t n = values.size();
  const hid_t space = n == 1 ? H5Screate(H5S_SCALAR) : H5Screate_simple(1, &n, nullptr);
  const hid_t a = H5Acreate2(file, name, H5T_IEEE_F64LE, space, H5P_DEFAULT, H5P_DEFAULT);
  H5Awrite(a, H5T_NATIVE_DOUBLE, values.data());
  H5Aclose(a);
  H5Sclose(space);
}

/// Creates a dataset of `dims` and file type `type` and returns it open (the caller closes it);
/// writes `data` (in memory type `mem_type`) unless it is null. `chunk` empty: contiguous; else
/// chunked with that shape, deflate-compressed when `deflate` (BROAD: one chunk of the dataset's
/// shape, deflate).
inline hid_t h5_dataset_open(hid_t file, const char* name, hid_t type, const std::vector<hsize_t>& dims,
                             const void* data, hid_t mem_type, const std::vector<hsize_t>& chunk = {},
                             bool deflate = false) {
  const hid_t space = H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr);
  const hid_t dcpl = H5Pcreate(H5P_DATASET_CREATE);
  if (!chunk.empty()) {
    H5Pset_chunk(dcpl, static_cast<int>(chunk.size()), chunk.data());
    if (deflate) H5Pset_deflate(dcpl, 4);
  }
  const hid_t ds = H5Dcreate2(file, name, type, space, H5P_DEFAULT, dcpl, H5P_DEFAULT);
  if (data != nullptr) H5Dwrite(ds, mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data);
  H5Pclose(dcpl);
  H5Sclose(space);
  return ds;
}

inline void h5_dataset(hid_t file, const char* name, hid_t type, const std::vector<hsize_t>& dims, const void* data,
                       hid_t mem_type, const std::vector<hsize_t>& chunk = {}, bool deflate = false) {
  H5Dclose(h5_dataset_open(file, name, type, dims, data, mem_type, chunk, deflate));
}

/// The datasets of a BROAD trial of `rows` samples at 285.714 Hz into an open file, each one
/// deflate-compressed chunk as in BROAD's files, but those named in `skip` (a test adds its own):
/// slow rotation about z, the reference quaternion NaN in row 5 and the position in row 6, the
/// movement mask (int8 enum FALSE/TRUE) set for rows 4 to 11.
inline void write_broad_datasets(hid_t file, std::size_t rows, const std::set<std::string>& skip = {}) {
  if (!skip.contains("sampling_rate")) h5_attribute(file, "sampling_rate", {285.714});
  std::vector<double> gyr, acc, mag, quat, pos;
  std::vector<std::int8_t> movement;
  for (std::size_t i = 0; i < rows; ++i) {
    const double t = static_cast<double>(i) / 285.714;
    gyr.insert(gyr.end(), {0.01 * std::sin(t), -0.02, 0.3});
    acc.insert(acc.end(), {0.05, -0.1, 9.81});
    mag.insert(mag.end(), {20.5, -3.25, -39.0});
    const double h = 0.15 * t;
    if (i == 5) {
      quat.insert(quat.end(), {NAN, NAN, NAN, NAN});
    } else {
      quat.insert(quat.end(), {std::cos(h), 0.0, 0.0, std::sin(h)});
    }
    if (i == 6) {
      pos.insert(pos.end(), {NAN, NAN, NAN});
    } else {
      pos.insert(pos.end(), {0.1 * t, 0.5, 1.25});
    }
    movement.push_back(i >= 4 && i < 12 ? 1 : 0);
  }
  const hsize_t n = rows;
  const auto add = [&](const char* name, const std::vector<double>& v, hsize_t cols) {
    if (skip.contains(name)) return;
    h5_dataset(file, name, H5T_IEEE_F64LE, {n, cols}, v.data(), H5T_NATIVE_DOUBLE, {n, cols}, true);
  };
  add("imu_gyr", gyr, 3);
  add("imu_acc", acc, 3);
  add("imu_mag", mag, 3);
  add("opt_quat", quat, 4);
  add("opt_pos", pos, 3);
  if (!skip.contains("movement")) {
    const hid_t e = H5Tenum_create(H5T_NATIVE_INT8);
    const std::int8_t no = 0;
    const std::int8_t yes = 1;
    H5Tenum_insert(e, "FALSE", &no);
    H5Tenum_insert(e, "TRUE", &yes);
    h5_dataset(file, "movement", e, {n}, movement.data(), e, {n}, true);
    H5Tclose(e);
  }
}

/// A whole BROAD-like trial at `path`.
inline void write_broad(const std::filesystem::path& path, std::size_t rows = 16) {
  const H5Out f(path);
  write_broad_datasets(f.id(), rows);
}

/// The bytes of a file.
inline std::vector<std::byte> file_bytes(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  const std::vector<char> chars{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  std::vector<std::byte> out(chars.size());
  for (std::size_t i = 0; i < chars.size(); ++i) out[i] = static_cast<std::byte>(chars[i]);
  return out;
}

}  // namespace nav4d::test
