/// @file
/// @brief nav4d.spacetime: the paper's space-time model (Eqs. 1-11) on NumPy arrays.
#include <pybind11/eigen.h>

#include <sstream>

#include "bindings.hpp"
#include "nav4d/core/enum_names.hpp"
#include "nav4d/spacetime/lorentz.hpp"
#include "nav4d/spacetime/metric.hpp"
#include "nav4d/spacetime/rotation4.hpp"
#include "nav4d/spacetime/spacetime_pose.hpp"
#include "nav4d/spacetime/translation4.hpp"

namespace nav4d::python {

namespace {

using spacetime::Angles6;
using spacetime::SpacetimePose;

template <int R, int C>
Eigen::Matrix<double, R, C> fixed_matrix(const py::handle& obj, const std::string& name) {
  auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(obj);
  if (!a || a.ndim() != 2 || a.shape(0) != R || a.shape(1) != C) {
    throw InvalidArgument(name + ": is a " + describe(obj) + ": expected a " + std::to_string(R) + "x" +
                          std::to_string(C) + " matrix of numbers");
  }
  Eigen::Matrix<double, R, C> m;
  for (int i = 0; i < R; ++i)
    for (int j = 0; j < C; ++j) m(i, j) = a.at(i, j);
  return m;
}

Angles6 angles_from(const py::handle& obj) {
  const Eigen::Matrix<double, 6, 1> a = fixed_vector<6>(obj, "angles (psi, theta, phi, psi_p, theta_p, phi_p)");
  return {a[0], a[1], a[2], a[3], a[4], a[5]};
}

py::dict angles_dict(const Angles6& a) {
  py::dict d;
  d["psi"] = a.psi;
  d["theta"] = a.theta;
  d["phi"] = a.phi;
  d["psi_p"] = a.psi_p;
  d["theta_p"] = a.theta_p;
  d["phi_p"] = a.phi_p;
  return d;
}

Eigen::Vector3d velocity(const py::handle& v) { return fixed_vector<3>(v, "v (vx, vy, vz in m/s)"); }

}  // namespace

void bind_spacetime(py::module_& m) {
  m.attr("PAPER_SPEED_OF_LIGHT") = spacetime::kPaperSpeedOfLight;
  m.attr("SPEED_OF_LIGHT_SI") = spacetime::kSpeedOfLightSI;
  m.def(
      "lorentz_factor",
      [](const py::object& v, double c) {
        if (py::isinstance<py::float_>(v) || py::isinstance<py::int_>(v))
          return spacetime::lorentz_factor(v.cast<double>(), c);
        return spacetime::lorentz_factor(velocity(v), c);
      },
      py::arg("v"), py::arg("c"),
      "Lorentz factor Gamma = 1 / sqrt(1 - (v/c)^2), Eq. (4), of a speed (float, m/s) or a velocity (3 numbers). "
      "Raises SuperluminalError when |v| >= c, InvalidArgument for NaN, inf or c <= 0.");
  m.def("lorentz_factor_minus_one", &spacetime::lorentz_factor_minus_one, py::arg("speed"), py::arg("c"),
        "Gamma - 1 without cancellation: beta^2 Gamma^2 / (Gamma + 1).");
  m.def("beta", &spacetime::beta, py::arg("speed"), py::arg("c"), "beta = |v| / c; raises unless 0 <= speed < c.");
  m.def("rapidity", &spacetime::rapidity, py::arg("speed"), py::arg("c"), "Rapidity w = atanh(beta).");
  m.def(
      "boost", [](const py::object& v, double c) { return spacetime::boost(velocity(v), c); }, py::arg("v"),
      py::arg("c"),
      "The general boost matrix Lambda(v) of Eq. (9), 4x4 in index order (zeta, x, y, z); Lambda(0) = I exactly.");
  m.def(
      "relative_velocity",
      [](const py::object& u, const py::object& v, double c) {
        return spacetime::relative_velocity(fixed_vector<3>(u, "u"), velocity(v), c);
      },
      py::arg("u"), py::arg("v"), py::arg("c"),
      "Velocity of an object moving at u as seen from a frame moving at v (relativistic subtraction).");
  m.def(
      "four_vector",
      [](double t_s, const py::object& p, double c) {
        return spacetime::four_vector(t_s, fixed_vector<3>(p, "p (x, y, z in m)"), c);
      },
      py::arg("t_s"), py::arg("p"), py::arg("c"), "The four-vector chi = (c t, x, y, z) of Eq. (2).");
  m.def("minkowski_metric", &spacetime::minkowski_metric, "The metric diag(1, -1, -1, -1) of Eq. (1).");
  m.def(
      "interval", [](const py::object& d) { return spacetime::interval(fixed_vector<4>(d, "d")); }, py::arg("d"),
      "The squared interval s^2 = zeta^2 - x^2 - y^2 - z^2 of a four-vector difference (Eq. 1).");
  m.def("rot_xy", &spacetime::rot_xy, py::arg("psi"), "R_xy(psi): yaw about z, 4x4 on (zeta, x, y, z).");
  m.def("rot_xz", &spacetime::rot_xz, py::arg("theta"), "R_xz(theta): pitch about y.");
  m.def("rot_yz", &spacetime::rot_yz, py::arg("phi"), "R_yz(phi): roll about x.");
  m.def("rot_zeta_z", &spacetime::rot_zeta_z, py::arg("psi_p"), "R_zeta,z(psi'): the z-zeta plane.");
  m.def("rot_zeta_y", &spacetime::rot_zeta_y, py::arg("theta_p"), "R_zeta,y(theta'): the y-zeta plane.");
  m.def("rot_zeta_x", &spacetime::rot_zeta_x, py::arg("phi_p"), "R_zeta,x(phi'): the x-zeta plane.");
  m.def(
      "rotation6", [](const py::object& a) { return spacetime::rotation6(angles_from(a)); }, py::arg("angles"),
      "R_6 = R_zeta,z(psi') R_zeta,y(theta') R_zeta,x(phi') R_xy(psi) R_xz(theta) R_yz(phi) of the six angles "
      "(psi, theta, phi, psi_p, theta_p, phi_p), radians.");
  m.def(
      "angles6", [](const py::object& r) { return angles_dict(spacetime::angles6(fixed_matrix<4, 4>(r, "r"))); },
      py::arg("r"),
      "The six angles of a 4x4 rotation (the inverse of rotation6), as a dict psi, theta, phi, psi_p, theta_p, "
      "phi_p.");
  m.def(
      "tau_gamma",
      [](const py::object& v, double c, const std::string& reading) {
        const auto r = value_of(spacetime::kTauReadingNames, reading);
        if (!r) {
          throw InvalidArgument("reading: is '" + reading + "': expected " + names_list(spacetime::kTauReadingNames));
        }
        return spacetime::tau_gamma(velocity(v), c, *r);
      },
      py::arg("v"), py::arg("c"), py::arg("reading") = "gamma",
      "tau_Gamma of a velocity under a reading of Eq. (8) (docs/equations.md).");

  py::class_<SpacetimePose>(m, "SpacetimePose",
                            "The 10-DoF space-time pose chi = (R_6 | T_4) of Eq. (3): 4 translations and 6 rotations; "
                            "acts on four-vectors as chi' = R_6 chi + T_4.")
      .def(py::init<>(), "The identity pose.")
      .def(py::init([](const py::object& t, const py::object& a) {
             return SpacetimePose(fixed_vector<4>(t, "translation (T_zeta, T_x, T_y, T_z)"), angles_from(a));
           }),
           py::arg("translation"), py::arg("angles"),
           "From the 4 translations (T_zeta, T_x, T_y, T_z) and the 6 angles (psi, theta, phi, psi_p, theta_p, "
           "phi_p), radians.")
      .def_static(
          "from_matrix", [](const py::object& mm) { return SpacetimePose::from_matrix(fixed_matrix<5, 5>(mm, "m")); },
          py::arg("m"), "From a 5x5 homogeneous matrix [R_6 T_4; 0 1] (R_6 a rotation, tolerance 1e-6).")
      .def("matrix", &SpacetimePose::matrix, "The 5x5 homogeneous matrix [R_6 T_4; 0 1].")
      .def_property_readonly("rotation", &SpacetimePose::rotation, "R_6, 4x4.")
      .def_property_readonly("translation", &SpacetimePose::translation, "T_4 = (T_zeta, T_x, T_y, T_z).")
      .def_property_readonly(
          "angles", [](const SpacetimePose& p) { return angles_dict(p.angles()); }, "The six angles, a dict.")
      .def("inverse", &SpacetimePose::inverse)
      .def(
          "act", [](const SpacetimePose& p, const py::object& chi) { return p.act(fixed_vector<4>(chi, "chi")); },
          py::arg("chi"), "chi' = R_6 chi + T_4.")
      .def(
          "se3", [](const SpacetimePose& p) { return Eigen::Matrix4d(p.se3().matrix()); },
          "The spatial part as a 4x4 SE(3) matrix.")
      .def("__mul__", &SpacetimePose::operator*, py::is_operator())
      .def("__repr__", [](const SpacetimePose& p) {
        const auto t = p.translation();
        const auto a = p.angles();
        std::ostringstream os;
        os << "SpacetimePose(translation=[" << t[0] << ", " << t[1] << ", " << t[2] << ", " << t[3] << "], angles=["
           << a.psi << ", " << a.theta << ", " << a.phi << ", " << a.psi_p << ", " << a.theta_p << ", " << a.phi_p
           << "])";
        return os.str();
      });
}

}  // namespace nav4d::python
