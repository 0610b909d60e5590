/// @file
/// @brief nav4d.io (recordings as NumPy views, trajectory files) and nav4d.sim (the built-in walk).
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <cstddef>
#include <memory>
#include <type_traits>

#include "bindings.hpp"
#include "nav4d/io/recording_io.hpp"
#include "nav4d/io/trajectory_io.hpp"
#include "nav4d/sim/walk_simulator.hpp"

namespace nav4d::python {

namespace {

using RecordingPtr = std::shared_ptr<imu::Recording>;

static_assert(std::is_standard_layout_v<imu::ImuSample> && std::is_standard_layout_v<imu::MagSample>);

/// A view of `count` records of `stride` bytes at `base + offset`: shape (count,) or (count, 3)
/// of T, read-only, keeping the recording alive.
template <class T>
py::array view(const RecordingPtr& rec, const void* first, std::size_t count, std::size_t stride, std::size_t offset,
               int columns) {
  const auto* p = reinterpret_cast<const T*>(static_cast<const char*>(first) + offset);
  std::vector<py::ssize_t> shape{static_cast<py::ssize_t>(count)}, strides{static_cast<py::ssize_t>(stride)};
  if (columns > 1) {
    shape.push_back(columns);
    strides.push_back(sizeof(T));
  }
  // The capsule owns a reference to the recording: the array outlives nothing it points into.
  py::capsule owner(new RecordingPtr(rec), [](void* q) { delete static_cast<RecordingPtr*>(q); });
  py::array a(py::dtype::of<T>(), shape, strides, p, owner);
  py::detail::array_proxy(a.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
  return a;
}

py::dict truth_arrays(const imu::Recording& r) {
  const auto n = static_cast<py::ssize_t>(r.truth.size());
  py::array_t<std::int64_t> t(n);
  py::array_t<double> p({n, py::ssize_t{3}}), q({n, py::ssize_t{4}});
  auto tt = t.mutable_unchecked<1>();
  auto pp = p.mutable_unchecked<2>();
  auto qq = q.mutable_unchecked<2>();
  for (py::ssize_t i = 0; i < n; ++i) {
    const auto& s = r.truth[static_cast<std::size_t>(i)];
    tt(i) = s.t_ns;
    for (int k = 0; k < 3; ++k) pp(i, k) = s.p_world[k];
    qq(i, 0) = s.q_world_body.w();
    qq(i, 1) = s.q_world_body.x();
    qq(i, 2) = s.q_world_body.y();
    qq(i, 3) = s.q_world_body.z();
  }
  py::dict d;
  d["t_ns"] = t;
  d["p_world"] = p;
  d["q_wxyz"] = q;
  return d;
}

}  // namespace

void bind_io(py::module_& m) {
  py::class_<imu::Recording, RecordingPtr>(
      m, "Recording",
      "A recording: IMU samples (strictly increasing stamps), optional magnetometer, truth and GNSS. The sample "
      "arrays are read-only views of the C++ buffers (no copies).")
      .def_readonly("source", &imu::Recording::source)
      .def_property_readonly("format", [](const imu::Recording& r) { return std::string(imu::to_string(r.format)); })
      .def_property_readonly("imu_t_ns",
                             [](const RecordingPtr& r) {
                               return view<std::int64_t>(r, r->imu.data(), r->imu.size(), sizeof(imu::ImuSample),
                                                         offsetof(imu::ImuSample, t_ns), 1);
                             })
      .def_property_readonly("gyro_radps",
                             [](const RecordingPtr& r) {
                               return view<double>(r, r->imu.data(), r->imu.size(), sizeof(imu::ImuSample),
                                                   offsetof(imu::ImuSample, gyro_radps), 3);
                             })
      .def_property_readonly("accel_mps2",
                             [](const RecordingPtr& r) {
                               return view<double>(r, r->imu.data(), r->imu.size(), sizeof(imu::ImuSample),
                                                   offsetof(imu::ImuSample, accel_mps2), 3);
                             })
      .def_property_readonly("mag_t_ns",
                             [](const RecordingPtr& r) {
                               return view<std::int64_t>(r, r->mag.data(), r->mag.size(), sizeof(imu::MagSample),
                                                         offsetof(imu::MagSample, t_ns), 1);
                             })
      .def_property_readonly("mag_ut",
                             [](const RecordingPtr& r) {
                               return view<double>(r, r->mag.data(), r->mag.size(), sizeof(imu::MagSample),
                                                   offsetof(imu::MagSample, field_ut), 3);
                             })
      .def_property_readonly(
          "truth", [](const imu::Recording& r) { return truth_arrays(r); },
          "Ground truth as a dict of arrays: t_ns (N,), p_world (N, 3), q_wxyz (N, 4) (copies).")
      .def_property_readonly(
          "noise", [](const imu::Recording& r) { return noise_dict(r.noise); },
          "The IMU noise model (sensor.yaml, a simulator's), a dict, or None.")
      .def_property_readonly("rate_hz", &imu::Recording::imu_rate_hz, "The median IMU rate, Hz.")
      .def("__len__", [](const imu::Recording& r) { return r.imu.size(); })
      .def("__repr__", [](const imu::Recording& r) {
        return "<nav4d.io.Recording " + std::string(imu::to_string(r.format)) + " '" + r.source +
               "': " + std::to_string(r.imu.size()) + " IMU, " + std::to_string(r.mag.size()) + " magnetometer, " +
               std::to_string(r.truth.size()) + " truth samples>";
      });

  m.def(
      "read_recording",
      [](const std::filesystem::path& path, std::optional<double> rate_hz) {
        io::ReadOptions o;
        o.rate_hz = rate_hz;
        py::gil_scoped_release release;
        return std::make_shared<imu::Recording>(io::read_recording(path, o));
      },
      py::arg("path"), py::arg("rate_hz") = py::none(),
      "Reads a recording, choosing the reader by what path is: a comma2k19 segment, an ASL/EuRoC folder, a BROAD "
      ".hdf5 trial, otherwise a CSV log (rate_hz for logs without a time column). Raises ParseError naming "
      "file:line:field, IoError.");
  m.def(
      "write_tum",
      [](const std::filesystem::path& file, const py::object& poses) {
        const auto p = poses_from_array(poses, "poses");
        io::write_tum(file, p);
      },
      py::arg("file"), py::arg("poses"),
      "Writes a trajectory (POSE_DTYPE array) as TUM 't x y z qx qy qz qw', atomically.");
  m.def(
      "write_trajectory4d",
      [](const std::filesystem::path& file, const py::object& poses) {
        const auto p = poses_from_array(poses, "poses");
        io::write_trajectory4d(file, p);
      },
      py::arg("file"), py::arg("poses"), "Writes trajectory4d.csv (docs/formats.md), atomically.");
  m.def(
      "read_trajectory4d",
      [](const std::filesystem::path& file) { return poses_to_array(io::read_trajectory4d(file)); }, py::arg("file"),
      "Reads trajectory4d.csv into a POSE_DTYPE array.");
}

void bind_sim(py::module_& m) {
  m.def(
      "walk",
      [](std::uint64_t seed, double duration_s, bool with_mag) {
        sim::WalkSettings w;
        w.seed = seed;
        w.duration_s = duration_s;
        w.with_mag = with_mag;
        py::gil_scoped_release release;
        return std::make_shared<imu::Recording>(sim::simulate_walk(w));
      },
      py::arg("seed") = 1, py::arg("duration_s") = 120.0, py::arg("with_mag") = true,
      "The built-in simulated walk (nav4d run's default input): IMU, magnetometer and exact truth, deterministic "
      "per seed.");
}

}  // namespace nav4d::python
