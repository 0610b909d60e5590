/// @file
/// @brief The files of a GNSS-referenced run: the geodetic track and gnss_fixes.csv.
#include <fstream>

#include "latency.hpp"
#include "nav4d/core/atomic_file.hpp"
#include "nav4d/core/error.hpp"
#include "nav4d/core/format.hpp"
#include "nav4d/core/parse.hpp"
#include "nav4d/geo/geodesy.hpp"
#include "nav4d/gnss/gnss_inertial.hpp"

namespace nav4d::gnss {

using detail::seconds;
using Eigen::Matrix3d;
using Eigen::Vector3d;

std::vector<geo::TrackPoint> geodetic_track(const std::vector<imu::Pose4D>& poses, WorldFrame frame,
                                            const Geodetic& datum, const std::vector<SigmaSample>& sigma) {
  const geo::LocalFrame enu(datum);
  const Matrix3d r_enu_frame = rotation_from_enu(frame).transpose();
  std::vector<geo::TrackPoint> out;
  out.reserve(poses.size());
  std::size_t k = 0;
  for (const auto& p : poses) {
    while (k + 1 < sigma.size() && sigma[k + 1].t_ns <= p.t_ns) ++k;
    geo::TrackPoint t;
    t.t_s = seconds(p.t_ns);
    t.ecef = enu.ecef_from_enu(r_enu_frame * p.p);
    t.g = geo::geodetic_from_ecef(t.ecef);
    t.sigma_h_m = !sigma.empty() && sigma[k].t_ns <= p.t_ns ? sigma[k].sigma_h_m : 0.0;
    out.push_back(t);
  }
  return out;
}

void write_fixes_csv(const std::filesystem::path& file, const std::vector<FixUse>& fixes, WorldFrame frame) {
  const Matrix3d r = rotation_from_enu(frame);
  write_file_atomically(file, [&](std::ostream& o) {
    o << "t_s,east_m,north_m,up_m,used\n";
    for (const auto& f : fixes) {
      const Vector3d p = r * f.p_enu;
      o << fmt_num(seconds(f.t_ns)) << ',' << fmt_num(p.x(), 4) << ',' << fmt_num(p.y(), 4) << ',' << fmt_num(p.z(), 4)
        << ',' << (f.used ? 1 : 0) << '\n';
    }
  });
}

std::vector<FixUse> read_fixes_csv(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) throw IoError("cannot open '" + file.string() + "'");
  std::vector<FixUse> out;
  std::string line;
  std::size_t n = 0;
  while (std::getline(in, line)) {
    ++n;
    if (n == 1 || line.empty()) continue;
    std::vector<double> v;
    try {
      v = parse_number_list(line, 5, "row");
    } catch (const InvalidArgument& e) {
      throw ParseError(file.string(), n, "row", std::string(e.what()) + " (t_s,east_m,north_m,up_m,used)");
    }
    out.push_back({static_cast<std::int64_t>(std::llround(v[0] * 1e9)), Vector3d(v[1], v[2], v[3]), v[4] != 0.0});
  }
  return out;
}

}  // namespace nav4d::gnss
