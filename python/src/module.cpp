/// @file
/// @brief The extension module `nav4d._nav4d` (imported as `nav4d`): its submodules, nav4d's
/// error classes as Python exceptions, and the helpers every binding shares.
#include <Python.h>

#include <cmath>
#include <sstream>

#include "bindings.hpp"
#include "nav4d/core/version.hpp"

namespace nav4d::python {

namespace {

/// The exception classes, created once at import and alive as long as the interpreter (held by
/// the module too).
struct Exceptions {
  PyObject* error = nullptr;
  PyObject* invalid_argument = nullptr;
  PyObject* superluminal = nullptr;
  PyObject* parse = nullptr;
  PyObject* data = nullptr;
  PyObject* io = nullptr;
  PyObject* no_result = nullptr;
};
Exceptions g_exc;

PyObject* new_exception(py::module_& m, const char* name, py::tuple bases, const char* doc) {
  const std::string qualified = std::string("nav4d.") + name;
  PyObject* type = PyErr_NewExceptionWithDoc(qualified.c_str(), doc, bases.ptr(), nullptr);
  if (type == nullptr) throw py::error_already_set();
  m.add_object(name, py::handle(type));  // the module keeps a reference; g_exc borrows it
  return type;
}

/// Raises `type(message)` with extra attributes.
void raise(PyObject* type, const char* message, const py::dict& attributes = {}) {
  py::object e = py::reinterpret_borrow<py::object>(type)(message);
  for (const auto& [k, v] : attributes) e.attr(k) = v;
  PyErr_SetObject(type, e.ptr());
}

}  // namespace

void bind_errors(py::module_& m) {
  const py::handle runtime(PyExc_RuntimeError), value(PyExc_ValueError), os(PyExc_OSError);
  g_exc.error = new_exception(m, "Error", py::make_tuple(runtime), "Base of every error nav4d raises on purpose.");
  const py::handle error(g_exc.error);
  g_exc.invalid_argument =
      new_exception(m, "InvalidArgument", py::make_tuple(error, value),
                    "An argument outside a function's domain; the message names it, its value and the allowed range.");
  g_exc.superluminal = new_exception(
      m, "SuperluminalError", py::make_tuple(py::handle(g_exc.invalid_argument)),
      "A speed reached or passed c, where the Lorentz factor is undefined (attributes speed and c, m/s).");
  g_exc.parse = new_exception(m, "ParseError", py::make_tuple(error, value),
                              "A data file could not be parsed; 'file:line: field: message' (attributes file, line, "
                              "field).");
  g_exc.data = new_exception(m, "DataError", py::make_tuple(error, value),
                             "A data file parsed, but a value in it is out of range or inconsistent.");
  g_exc.io =
      new_exception(m, "IoError", py::make_tuple(error, os), "A file or folder could not be opened, read or written.");
  g_exc.no_result = new_exception(m, "NoResult", py::make_tuple(error),
                                  "The computation ran but has no result (for example no path exists).");
  py::register_exception_translator([](std::exception_ptr p) {
    if (!set_python_error(p) && p) std::rethrow_exception(p);  // not nav4d's: pybind11's own translation
  });
}

bool set_python_error(std::exception_ptr p) {
  try {
    if (p) std::rethrow_exception(p);
  } catch (const SuperluminalError& e) {
    py::dict a;
    a["speed"] = e.speed();
    a["c"] = e.c();
    raise(g_exc.superluminal, e.what(), a);
  } catch (const InvalidArgument& e) {
    raise(g_exc.invalid_argument, e.what());
  } catch (const ParseError& e) {
    py::dict a;
    a["file"] = e.file();
    a["line"] = e.line();
    a["field"] = e.field();
    raise(g_exc.parse, e.what(), a);
  } catch (const DataError& e) {
    raise(g_exc.data, e.what());
  } catch (const IoError& e) {
    raise(g_exc.io, e.what());
  } catch (const NoResult& e) {
    raise(g_exc.no_result, e.what());
  } catch (const Error& e) {
    raise(g_exc.error, e.what());
  } catch (...) {
    return false;
  }
  return p != nullptr;
}

std::string shape_text(std::initializer_list<py::ssize_t> shape) {
  std::string s = "(";
  const char* names[] = {"N", "M", "K"};
  std::size_t free = 0;
  for (std::size_t i = 0; i < shape.size(); ++i) {
    if (i > 0) s += ", ";
    const py::ssize_t n = shape.begin()[i];
    s += n < 0 ? std::string(names[std::min<std::size_t>(free++, 2)]) : std::to_string(n);
  }
  return s + (shape.size() == 1 ? ",)" : ")");
}

std::string describe(const py::handle& obj) {
  if (py::isinstance<py::array>(obj)) {
    const auto a = py::reinterpret_borrow<py::array>(obj);
    std::string s = std::string(py::str(a.dtype())) + " array of shape (";
    for (py::ssize_t i = 0; i < a.ndim(); ++i) s += (i > 0 ? ", " : "") + std::to_string(a.shape(i));
    return s + (a.ndim() == 1 ? ",)" : ")");
  }
  return std::string(py::str(py::type::handle_of(obj).attr("__name__")));
}

void reject_unknown(const py::dict& kwargs, const std::string& function, const std::string& known) {
  for (const auto& [k, v] : kwargs) {
    (void)v;
    throw InvalidArgument(function + ": unknown setting '" + std::string(py::str(k)) + "' (known: " + known + ")");
  }
}

py::array poses_to_array(const std::vector<imu::Pose4D>& poses) {
  py::array_t<PoseRecord> out(static_cast<py::ssize_t>(poses.size()));
  PoseRecord* r = out.mutable_data();
  for (const imu::Pose4D& p : poses) {
    *r++ = PoseRecord{p.t_ns,
                      p.p.x(),
                      p.p.y(),
                      p.p.z(),
                      p.v.x(),
                      p.v.y(),
                      p.v.z(),
                      p.q_world_body.w(),
                      p.q_world_body.x(),
                      p.q_world_body.y(),
                      p.q_world_body.z(),
                      p.speed,
                      p.gamma,
                      p.tau,
                      p.t_zeta,
                      p.zeta,
                      p.zeta_temporal,
                      p.angles.psi,
                      p.angles.theta,
                      p.angles.phi,
                      p.angles.psi_p,
                      p.angles.theta_p,
                      p.angles.phi_p,
                      p.flags,
                      p.rest_statistic};
  }
  return out;
}

std::vector<imu::Pose4D> poses_from_array(const py::handle& obj, const std::string& name) {
  if (!py::isinstance<py::array>(obj) ||
      !py::reinterpret_borrow<py::array>(obj).dtype().is(py::dtype::of<PoseRecord>())) {
    throw InvalidArgument(name + ": is a " + describe(obj) +
                          ": expected a trajectory array (the dtype of nav4d.imu.POSE_DTYPE, as run() and "
                          "Positioner.poses() return)");
  }
  const auto a = require_array<PoseRecord>(obj, name, {-1});
  std::vector<imu::Pose4D> poses(static_cast<std::size_t>(a.shape(0)));
  const PoseRecord* r = a.data();
  for (imu::Pose4D& p : poses) {
    p.t_ns = r->t_ns;
    p.p = {r->x, r->y, r->z};
    p.v = {r->vx, r->vy, r->vz};
    p.q_world_body = Eigen::Quaterniond(r->qw, r->qx, r->qy, r->qz);
    p.speed = r->speed;
    p.gamma = r->gamma;
    p.tau = r->tau;
    p.t_zeta = r->t_zeta;
    p.zeta = r->zeta;
    p.zeta_temporal = r->zeta_temporal;
    p.angles = {r->psi, r->theta, r->phi, r->psi_p, r->theta_p, r->phi_p};
    p.flags = r->flags;
    p.rest_statistic = r->rest_statistic;
    ++r;
  }
  return poses;
}

}  // namespace nav4d::python

PYBIND11_MODULE(_nav4d, m) {
  namespace np = nav4d::python;
  namespace py = pybind11;
  PYBIND11_NUMPY_DTYPE(np::PoseRecord, t_ns, x, y, z, vx, vy, vz, qw, qx, qy, qz, speed, gamma, tau, t_zeta, zeta,
                       zeta_temporal, psi, theta, phi, psi_p, theta_p, phi_p, flags, rest_statistic);
  m.doc() = "nav4d: 4D (space-time) robot navigation after Mueller and Kranzlmueller, from Python.";
  m.attr("__version__") = nav4d::version();
  np::bind_errors(m);
  auto spacetime = m.def_submodule("spacetime",
                                   "The paper's space-time model: metric, Lorentz factor and boost, the "
                                   "six plane rotations, the 10-DoF space-time pose.");
  np::bind_spacetime(spacetime);
  auto imu = m.def_submodule("imu", "The streaming 4D positioner: IMU samples in, 4D poses out.");
  imu.attr("POSE_DTYPE") = py::dtype::of<np::PoseRecord>();
  np::bind_imu(imu);
  auto io =
      m.def_submodule("io", "Recordings (ASL/EuRoC, CSV, BROAD, comma2k19) into arrays; TUM and trajectory4d.csv.");
  np::bind_io(io);
  auto sim = m.def_submodule("sim", "The built-in simulated inputs.");
  np::bind_sim(sim);
  auto stereo = m.def_submodule("stereo", "nav4d's semi-global matcher, depth, PFM, PLY and PNG files.");
  np::bind_stereo(stereo);
  auto planning = m.def_submodule("planning", "Space-time paths among moving obstacles.");
  np::bind_planning(planning);
  np::bind_run(m);
}
