/// @file
/// @brief GNSS/INS fusion (docs/gnss.md).
#include "nav4d/gnss/gnss_inertial.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <fstream>
#include <functional>
#include <limits>

#include "nav4d/core/atomic_file.hpp"
#include "nav4d/core/check.hpp"
#include "nav4d/core/error.hpp"
#include "nav4d/core/format.hpp"
#include "nav4d/core/parse.hpp"
#include "nav4d/core/statistics.hpp"
#include "nav4d/geo/geodesy.hpp"
#include "nav4d/spacetime/so3.hpp"

namespace nav4d::gnss {
namespace {

using Eigen::Matrix3d;
using Eigen::Vector3d;
using imu::InsFilter;
using spacetime::skew;

/// A fix in the ENU frame at its measurement epoch.
struct EnuFix {
  std::int64_t epoch_ns = 0;
  Vector3d p = Vector3d::Zero();
  double sigma_h = 0.0, sigma_v = 0.0;
  bool has_velocity = false;
  Eigen::Vector2d v_en = Eigen::Vector2d::Zero();
};

struct SpeedAiding {
  bool on = false;   ///< vehicle speed updates (with the constraint)
  bool nhc = false;  ///< the non-holonomic constraint alone, at speed_rate_hz, where there is no speed
  double scale = 1.0;
  Vector3d axis = Vector3d::UnitX();  ///< the travel axis in the body frame
};

struct Pass {
  std::vector<std::int64_t> used_epochs;  ///< epochs of the fixes the filter took
  imu::Trajectory4D trajectory;
  GnssStats counts;
  std::vector<SigmaSample> sigma;
  double nis_sum = 0.0;
  std::size_t nis_n = 0;
};

double seconds(std::int64_t ns) { return static_cast<double>(ns) * 1e-9; }

/// The fixes in ENU, each at its epoch (the log's where `per_fix_epochs`, else arrival - latency),
/// without those in outages or outside [t_first, t_last]; sorted by epoch.
std::vector<EnuFix> enu_fixes(const imu::Recording& rec, const geo::LocalFrame& enu, const GnssSettings& s,
                              bool per_fix_epochs, double latency_s, GnssStats& st, double velocity_extra_lag_s = 0.0) {
  std::vector<EnuFix> out;
  // A receiver whose velocity lags its position by velocity_extra_lag_s: each velocity moved to its
  // position's epoch with the central difference of its neighbours.
  const auto vel_of = [](const imu::GnssFix& f) {
    return Eigen::Vector2d(f.speed_mps * std::sin(f.course_rad), f.speed_mps * std::cos(f.course_rad));
  };
  const auto has_vel = [&](const imu::GnssFix& f) {
    return std::isfinite(f.speed_mps) && std::isfinite(f.course_rad) && f.speed_mps >= s.min_course_speed_mps;
  };
  const std::int64_t t0 = rec.imu.front().t_ns, t1 = rec.imu.back().t_ns;
  for (std::size_t fi = 0; fi < rec.gnss.size(); ++fi) {
    const imu::GnssFix& f = rec.gnss[fi];
    EnuFix e;
    e.epoch_ns = per_fix_epochs && f.epoch_t_ns ? *f.epoch_t_ns
                                                : f.t_ns - static_cast<std::int64_t>(std::llround(latency_s * 1e9));
    if (e.epoch_ns < t0 || e.epoch_ns > t1) {
      ++st.outside_span;
      continue;
    }
    const double rel = seconds(e.epoch_ns - t0);
    if (std::any_of(s.outages.begin(), s.outages.end(),
                    [&](const Outage& o) { return rel >= o.start_s && rel < o.start_s + o.duration_s; })) {
      ++st.in_outage;
      continue;
    }
    e.p = enu.enu_from_geodetic(f.position);
    e.sigma_h = f.sigma_h_m > 0 ? f.sigma_h_m : s.default_sigma_h_m;
    e.sigma_v = f.sigma_v_m > 0 ? f.sigma_v_m : s.default_sigma_v_m;
    if (s.use_velocity && std::isfinite(f.speed_mps) && std::isfinite(f.course_rad) &&
        f.speed_mps >= s.min_course_speed_mps) {
      e.has_velocity = true;
      e.v_en = vel_of(f);
      if (velocity_extra_lag_s != 0.0 && fi > 0 && fi + 1 < rec.gnss.size() && has_vel(rec.gnss[fi - 1]) &&
          has_vel(rec.gnss[fi + 1])) {
        const double span = seconds(rec.gnss[fi + 1].t_ns - rec.gnss[fi - 1].t_ns);
        if (span > 0 && span < 0.5) {
          e.v_en += (vel_of(rec.gnss[fi + 1]) - vel_of(rec.gnss[fi - 1])) / span * velocity_extra_lag_s;
        }
      }
    }
    out.push_back(e);
  }
  std::stable_sort(out.begin(), out.end(), [](const EnuFix& a, const EnuFix& b) { return a.epoch_ns < b.epoch_ns; });
  return out;
}

/// Body-to-ENU rotation with the travel axis (body x) along `heading_en` (a horizontal unit
/// vector) and the body's up from the specific force `f_up_body` (gravity plus acceleration
/// removed).
Eigen::Quaterniond attitude_from(const Vector3d& up_b, const Eigen::Vector2d& heading_en) {
  const Vector3d up = up_b.normalized();
  Vector3d fwd = Vector3d::UnitX() - Vector3d::UnitX().dot(up) * up;
  fwd.normalize();
  Matrix3d body, world;
  body.col(0) = fwd;
  body.col(1) = up.cross(fwd);
  body.col(2) = up;
  const Vector3d h(heading_en.x(), heading_en.y(), 0.0);
  world.col(0) = h.normalized();
  world.col(1) = Vector3d::UnitZ().cross(world.col(0));
  world.col(2) = Vector3d::UnitZ();
  return Eigen::Quaterniond(world * body.transpose()).normalized();
}

/// A ground vehicle's velocity in its own axes (the travel axis and two across it): the forward
/// speed when given, and zero lateral and vertical velocity (the non-holonomic constraint).
bool vehicle_update(InsFilter& f, const SpeedAiding& speed, const GnssSettings& s, std::optional<double> forward_mps) {
  const imu::NavState& x = f.state();
  const Matrix3d rt = x.q.toRotationMatrix().transpose();
  const Vector3d a = speed.axis;
  Vector3d b = a.cross(Vector3d::UnitZ());
  if (b.norm() < 0.1) b = a.cross(Vector3d::UnitY());
  b.normalize();
  Matrix3d axes;
  axes.row(0) = a.transpose();
  axes.row(1) = b.transpose();
  axes.row(2) = a.cross(b).transpose();
  const int first = forward_mps ? 0 : 1;  // without a speed, the constraint's two rows only
  const int rows = 3 - first;
  const Matrix3d hv = axes * rt;
  Eigen::MatrixXd h = Eigen::MatrixXd::Zero(rows, imu::kStateDim);
  h.block(0, 3, rows, 3) = hv.bottomRows(rows);
  h.block(0, 6, rows, 3) = (hv * skew(x.v)).bottomRows(rows);
  const Vector3d z(forward_mps.value_or(0.0), 0.0, 0.0);
  const Eigen::VectorXd y = (z - hv * x.v).tail(rows);
  Eigen::MatrixXd rn = Eigen::MatrixXd::Identity(rows, rows) * (s.nhc_sigma_mps * s.nhc_sigma_mps);
  if (forward_mps) rn(0, 0) = s.speed_sigma_mps * s.speed_sigma_mps;
  return f.update(y, h, rn, 30.0);
}

Pass run_pass(const imu::Recording& rec, const std::vector<EnuFix>& fixes, const imu::PositionerSettings& ps,
              const GnssSettings& s, const SpeedAiding& speed, bool smooth, const imu::ProgressFn& progress) {
  Pass pass;
  const Vector3d lever = s.lever_arm_m;
  const double gate = s.gate_chi2;
  std::size_t fi = 0, si = 0;
  const std::int64_t speed_step_ns = static_cast<std::int64_t>(std::llround(1e9 / s.speed_rate_hz));
  std::int64_t next_speed_ns = rec.imu.front().t_ns;
  std::int64_t last_used_ns = -1;
  GnssStats& st = pass.counts;
  const auto before = [&](imu::Positioner4D& pos, std::int64_t next_t_ns) {
    // Fixes and speed samples up to the next IMU sample, merged in time order.
    while (true) {
      const bool fix_due = fi < fixes.size() && fixes[fi].epoch_ns <= next_t_ns;
      const bool speed_due = speed.on && si < rec.speed.size() && rec.speed[si].t_ns <= next_t_ns;
      if (!fix_due && !speed_due) break;
      if (fix_due && (!speed_due || fixes[fi].epoch_ns <= rec.speed[si].t_ns)) {
        const EnuFix fix = fixes[fi++];
        pos.push_aiding(fix.epoch_ns, [&, fix](InsFilter& f, std::int64_t state_t_ns) -> std::uint32_t {
          const imu::NavState& x = f.state();
          const double dt = seconds(fix.epoch_ns - state_t_ns);  // (-1 IMU period, 0]
          const Matrix3d r = x.q.toRotationMatrix();
          const Vector3d rl = r * lever;
          Eigen::MatrixXd h = Eigen::MatrixXd::Zero(3, imu::kStateDim);
          h.block<3, 3>(0, 0).setIdentity();
          h.block<3, 3>(0, 3) = dt * Matrix3d::Identity();
          h.block<3, 3>(0, 6) = -skew(rl);
          const Eigen::VectorXd y = fix.p - (x.p + x.v * dt + rl);
          Eigen::MatrixXd rn = Eigen::MatrixXd::Zero(3, 3);
          rn.diagonal() << fix.sigma_h * fix.sigma_h, fix.sigma_h * fix.sigma_h, fix.sigma_v * fix.sigma_v;
          const Eigen::MatrixXd sm = h * f.covariance() * h.transpose() + rn;
          const auto ldlt = sm.ldlt();
          // The innovations' negative log-likelihood (up to a constant): a delay that inflates the
          // covariance does not look better for it.
          pass.nis_sum += std::min(y.dot(ldlt.solve(y)), 50.0) + ldlt.vectorD().array().log().sum();
          ++pass.nis_n;
          if (!f.update(y, h, rn, gate)) {
            ++st.rejected_gate;
            return imu::kFlagGnssRejected;
          }
          ++st.used;
          pass.used_epochs.push_back(fix.epoch_ns);
          if (last_used_ns >= 0) {
            const double gap = seconds(fix.epoch_ns - last_used_ns);
            if (gap > 1.0) ++st.gaps;
            st.longest_gap_s = std::max(st.longest_gap_s, gap);
          }
          last_used_ns = fix.epoch_ns;
          if (fix.has_velocity) {
            Eigen::MatrixXd hv = Eigen::MatrixXd::Zero(2, imu::kStateDim);
            hv(0, 3) = hv(1, 4) = 1.0;
            const Eigen::VectorXd yv = fix.v_en - f.state().v.head<2>();
            Eigen::MatrixXd rv = Eigen::MatrixXd::Identity(2, 2) * (s.velocity_sigma_mps * s.velocity_sigma_mps);
            if (f.update(yv, hv, rv, 13.8)) ++st.velocity_updates;
          }
          const auto& p = f.covariance();
          pass.sigma.push_back({fix.epoch_ns, std::sqrt(p(0, 0) + p(1, 1))});
          return imu::kFlagGnss;
        });
        continue;
      }
      const imu::SpeedSample sp = rec.speed[si++];
      if (sp.t_ns < next_speed_ns) continue;
      next_speed_ns = sp.t_ns + speed_step_ns;
      pos.push_aiding(sp.t_ns, [&, sp](InsFilter& f, std::int64_t) -> std::uint32_t {
        if (!vehicle_update(f, speed, s, speed.scale * sp.speed_mps)) return 0u;
        ++st.speed_updates;
        return imu::kFlagSpeed;
      });
    }
  };
  // The constraint alone (a ground vehicle without a speed sensor): lateral and vertical velocity
  // zero, at speed_rate_hz on the IMU's clock.
  std::int64_t next_nhc_ns = rec.imu.front().t_ns;
  const auto with_nhc = [&](imu::Positioner4D& pos, std::int64_t next_t_ns) {
    before(pos, next_t_ns);
    if (!speed.nhc || speed.on || next_t_ns < next_nhc_ns) return;
    next_nhc_ns = next_t_ns + speed_step_ns;
    pos.push_aiding(next_t_ns, [&](InsFilter& f, std::int64_t) -> std::uint32_t {
      if (!vehicle_update(f, speed, s, std::nullopt)) return 0u;
      ++st.speed_updates;
      return imu::kFlagSpeed;
    });
  };
  pass.trajectory = imu::run_positioning(rec, ps, smooth, progress, with_nhc);
  return pass;
}

/// The body-frame direction of travel: the median of v_body / |v| where |v| > 5 m/s (the body-frame
/// velocity does not depend on the world frame), keeping only the mount's tilt: its pitch is
/// observed through gravity in a pass without the vehicle constraint, its yaw is not (a straight
/// drive leaves the heading weakly observed, and that error would be read as a yawed mount).
Vector3d travel_axis(const imu::Trajectory4D& traj) {
  std::vector<double> xs, zs;
  for (const auto& p : traj.poses) {
    if (p.speed < 5.0) continue;
    const Vector3d vb = p.q_world_body.conjugate() * (p.v / p.speed);
    xs.push_back(vb.x());
    zs.push_back(vb.z());
  }
  if (xs.size() < 50) return Vector3d::UnitX();
  return Vector3d(*median(xs), 0.0, *median(zs)).normalized();
}

/// CAN speed * scale = GNSS ground speed: the median ratio where both exceed 3 m/s, each fix
/// against the speed `lag_s` before its arrival.
double speed_scale(const imu::Recording& rec, double lag_s) {
  const auto lag_ns = static_cast<std::int64_t>(std::llround(lag_s * 1e9));
  std::vector<double> ratios;
  std::size_t j = 0;
  for (const auto& f : rec.gnss) {
    if (!(f.speed_mps > 3.0)) continue;
    const std::int64_t t = f.t_ns - lag_ns;
    while (j + 1 < rec.speed.size() && rec.speed[j + 1].t_ns <= t) ++j;
    if (j + 1 >= rec.speed.size()) break;
    const auto& a = rec.speed[j];
    const auto& b = rec.speed[j + 1];
    if (a.t_ns > t) continue;
    const double w = seconds(t - a.t_ns) / std::max(1e-9, seconds(b.t_ns - a.t_ns));
    const double can = a.speed_mps + w * (b.speed_mps - a.speed_mps);
    if (can > 3.0) ratios.push_back(f.speed_mps / can);
  }
  if (ratios.size() < 10) return 1.0;
  return *median(ratios);
}

/// The least-squares minimum of cost over [0, max_s] on a 2.5 ms grid, refined by a parabola;
/// nullopt if no candidate has a finite cost.
std::optional<std::pair<double, double>> grid_minimum(const std::function<double(double)>& cost, double max_s) {
  constexpr double kStep = 0.0025;
  double best = 0.0, best_c = std::numeric_limits<double>::infinity();
  std::vector<double> costs;
  for (double d = 0.0; d <= max_s + 1e-9; d += kStep) {
    costs.push_back(cost(d));
    if (costs.back() < best_c) best_c = costs.back(), best = d;
  }
  if (!std::isfinite(best_c)) return std::nullopt;
  const auto k = static_cast<std::size_t>(std::lround(best / kStep));
  if (k > 0 && k + 1 < costs.size() && std::isfinite(costs[k - 1]) && std::isfinite(costs[k + 1])) {
    const double den = costs[k - 1] - 2.0 * costs[k] + costs[k + 1];
    if (den > 0) best += 0.5 * kStep * (costs[k - 1] - costs[k + 1]) / den;
  }
  return std::make_pair(best, std::sqrt(best_c));
}

/// The fix latency from the vehicle speed (not delayed): the d in [0, max_s] for which the
/// fixes' ground speeds best match the speed d earlier (a scale fitted per d). nullopt with fewer
/// than 20 fixes above min_speed inside the speed log. Returns the delay and the rms residual.
std::optional<std::pair<double, double>> latency_from_speed(const std::vector<imu::SpeedSample>& speed,
                                                            const std::vector<imu::GnssFix>& fixes, double min_speed,
                                                            double max_s, double* scale_out = nullptr) {
  if (speed.size() < 2) return std::nullopt;
  const auto speed_at = [&](std::int64_t t) -> std::optional<double> {
    if (t < speed[0].t_ns || t > speed[speed.size() - 1].t_ns) return std::nullopt;
    const auto it = std::upper_bound(speed.begin(), speed.end(), t,
                                     [](std::int64_t x, const imu::SpeedSample& s) { return x < s.t_ns; });
    const std::size_t k = std::min<std::size_t>(static_cast<std::size_t>(it - speed.begin()), speed.size() - 1);
    const std::size_t j = k == 0 ? 0 : k - 1;
    const double w =
        speed[k].t_ns > speed[j].t_ns ? seconds(t - speed[j].t_ns) / seconds(speed[k].t_ns - speed[j].t_ns) : 0.0;
    return speed[j].speed_mps + w * (speed[k].speed_mps - speed[j].speed_mps);
  };
  std::size_t usable = 0;
  for (const auto& f : fixes) usable += f.speed_mps >= min_speed;
  if (usable < 20) return std::nullopt;
  double scale = 1.0;
  const auto fit = [&](double d) {
    double sgc = 0.0, scc = 0.0, sgg = 0.0;
    std::size_t n = 0;
    for (const auto& f : fixes) {
      if (!(f.speed_mps >= min_speed)) continue;
      const auto c = speed_at(f.t_ns - static_cast<std::int64_t>(std::llround(d * 1e9)));
      if (!c) continue;
      sgc += f.speed_mps * *c, scc += *c * *c, sgg += f.speed_mps * f.speed_mps;
      ++n;
    }
    if (n < 20 || scc <= 0) return std::numeric_limits<double>::infinity();
    scale = sgc / scc;
    return std::max(0.0, (sgg - sgc * sgc / scc) / static_cast<double>(n));
  };
  const auto best = grid_minimum(fit, max_s);
  if (best && scale_out) {
    (void)fit(best->first);  // the scale at the chosen delay
    *scale_out = scale;
  }
  return best;
}

/// The fix latency from the acceleration: each fix's velocity difference to its neighbours (the
/// mean acceleration over their span, at arrival times) against the IMU's world-frame
/// acceleration (attitude of a first pass) averaged over the same span moved `d` earlier; the d
/// in [0, max_s] with the least squared difference (a constant offset removed). nullopt with
/// fewer than 20 usable fixes. Returns the delay and the rms residual.
std::optional<std::pair<double, double>> latency_from_acceleration(const imu::Recording& run_rec,
                                                                   const imu::Trajectory4D& pass, WorldFrame frame,
                                                                   const std::vector<imu::GnssFix>& fixes,
                                                                   double gravity, double min_speed, double max_s) {
  const auto& poses = pass.poses;
  const std::size_t n = std::min(poses.size(), run_rec.imu.size());
  if (n < 100) return std::nullopt;
  // Prefix sums of the IMU's horizontal acceleration over time.
  const Matrix3d r_enu_frame = rotation_from_enu(frame).transpose();
  const Vector3d g(0.0, 0.0, -gravity);
  std::vector<double> tt(n);
  std::vector<Eigen::Vector2d> prefix(n, Eigen::Vector2d::Zero());
  for (std::size_t i = 0; i < n; ++i) {
    tt[i] = seconds(run_rec.imu[i].t_ns);
    if (i == 0) continue;
    const Vector3d a0 = r_enu_frame * (poses[i - 1].q_world_body * run_rec.imu[i - 1].accel_mps2) + g;
    const Vector3d a1 = r_enu_frame * (poses[i].q_world_body * run_rec.imu[i].accel_mps2) + g;
    prefix[i] = prefix[i - 1] + 0.5 * (a0 + a1).head<2>() * (tt[i] - tt[i - 1]);
  }
  const auto integral_at = [&](double t) -> std::optional<Eigen::Vector2d> {
    if (t < tt[0] || t > tt[n - 1]) return std::nullopt;
    const auto it = std::upper_bound(tt.begin(), tt.end(), t);
    const std::size_t k = std::min<std::size_t>(static_cast<std::size_t>(it - tt.begin()), n - 1);
    const std::size_t j = k == 0 ? 0 : k - 1;
    const double w = tt[k] > tt[j] ? (t - tt[j]) / (tt[k] - tt[j]) : 0.0;
    return Eigen::Vector2d(prefix[j] + w * (prefix[k] - prefix[j]));
  };
  // The fixes' mean accelerations between neighbours.
  struct Obs {
    double t0, t1;
    Eigen::Vector2d a;
  };
  std::vector<Obs> obs;
  const auto vel = [&](const imu::GnssFix& f) {
    return Eigen::Vector2d(f.speed_mps * std::sin(f.course_rad), f.speed_mps * std::cos(f.course_rad));
  };
  const auto usable = [&](const imu::GnssFix& f) {
    return std::isfinite(f.speed_mps) && std::isfinite(f.course_rad) && f.speed_mps >= min_speed;
  };
  for (std::size_t i = 1; i + 1 < fixes.size(); ++i) {
    const auto& a = fixes[i - 1];
    const auto& b = fixes[i + 1];
    const double t0 = seconds(a.t_ns), t1 = seconds(b.t_ns);
    if (!usable(a) || !usable(b) || t1 - t0 > 0.5 || t1 <= t0) continue;
    obs.push_back({t0, t1, (vel(b) - vel(a)) / (t1 - t0)});
  }
  if (obs.size() < 20) return std::nullopt;
  const auto cost = [&](double d) {
    std::vector<Eigen::Vector2d> diff;
    for (const auto& o : obs) {
      const auto i0 = integral_at(o.t0 - d), i1 = integral_at(o.t1 - d);
      if (!i0 || !i1) continue;
      diff.push_back(o.a - (*i1 - *i0) / (o.t1 - o.t0));
    }
    if (diff.size() < 20) return std::numeric_limits<double>::infinity();
    Eigen::Vector2d mean = Eigen::Vector2d::Zero();
    for (const auto& x : diff) mean += x;
    mean /= static_cast<double>(diff.size());
    double c = 0.0;
    for (const auto& x : diff) c += (x - mean).squaredNorm();
    return c / static_cast<double>(diff.size());
  };
  return grid_minimum(cost, max_s);
}

}  // namespace

Outage parse_outage(const std::string& text) {
  const auto colon = text.find(':');
  const auto fail = [&]() -> Outage {
    throw InvalidArgument("outage '" + text + "' must be START:DURATION in seconds (e.g. 20:10), both >= 0");
  };
  if (colon == std::string::npos) return fail();
  const auto a = parse_double(std::string_view(text).substr(0, colon));
  const auto b = parse_double(std::string_view(text).substr(colon + 1));
  if (!a || !b || !std::isfinite(*a) || !std::isfinite(*b) || *a < 0 || *b <= 0) return fail();
  return {*a, *b};
}

void GnssSettings::validate() const {
  if (latency_s) require_in_range("GNSS latency_s", *latency_s, -1.0, 5.0);
  require_finite("GNSS lever_arm_m", lever_arm_m);
  if (lever_arm_m.norm() > 10.0) {
    throw InvalidArgument("GNSS lever arm |" + fmt_num(lever_arm_m.norm()) + "| m must be at most 10 m");
  }
  if (origin) geo::require_valid(*origin, "GNSS origin");
  require_positive("GNSS default_sigma_h_m", default_sigma_h_m);
  require_positive("GNSS default_sigma_v_m", default_sigma_v_m);
  require_positive("GNSS velocity_sigma_mps", velocity_sigma_mps);
  require_non_negative("GNSS min_course_speed_mps", min_course_speed_mps);
  require_positive("GNSS gate_chi2", gate_chi2);
  require_positive("GNSS speed_sigma_mps", speed_sigma_mps);
  require_positive("GNSS nhc_sigma_mps", nhc_sigma_mps);
  require_in_range("GNSS speed_rate_hz", speed_rate_hz, 0.1, 1000.0);
  require_in_range("GNSS latency_search_max_s", latency_search_max_s, 0.0, 5.0);
  for (const auto& o : outages) {
    if (!(o.start_s >= 0) || !(o.duration_s > 0)) {
      throw InvalidArgument("GNSS outage " + fmt_num(o.start_s) + ":" + fmt_num(o.duration_s) +
                            " must have start >= 0 and duration > 0");
    }
  }
}

GnssResult run_gnss_inertial(const imu::Recording& rec, const imu::PositionerSettings& positioner,
                             const GnssSettings& settings, bool smooth, const imu::ProgressFn& progress) {
  settings.validate();
  positioner.validate();
  if (rec.imu.size() < 2) throw InvalidArgument("recording '" + rec.source + "' has fewer than 2 IMU samples");
  if (rec.gnss.size() < 2) {
    throw InvalidArgument("recording '" + rec.source + "' has " + std::to_string(rec.gnss.size()) +
                          " GNSS fixes; at least 2 are needed");
  }
  if (rec.gnss.back().t_ns < rec.imu.front().t_ns || rec.gnss.front().t_ns > rec.imu.back().t_ns) {
    throw InvalidArgument("the GNSS fixes (" + fmt_num(seconds(rec.gnss.front().t_ns), 3) + " to " +
                          fmt_num(seconds(rec.gnss.back().t_ns), 3) + " s) do not overlap the IMU's span (" +
                          fmt_num(seconds(rec.imu.front().t_ns), 3) + " to " +
                          fmt_num(seconds(rec.imu.back().t_ns), 3) + " s): are both on the same clock?");
  }
  GnssResult out;
  GnssStats& st = out.stats;
  st.fixes = rec.gnss.size();
  st.datum = settings.origin ? *settings.origin : rec.datum ? *rec.datum : rec.gnss[0].position;
  st.lever_arm_m = settings.lever_arm_m;
  const geo::LocalFrame enu(st.datum);
  st.gravity_mps2 = geo::normal_gravity(st.datum);

  // Latency: the setting, the log's own epochs, or the search below. The log's value is noted
  // whichever is used.
  std::string log_note;
  if (std::all_of(rec.gnss.begin(), rec.gnss.end(), [](const auto& f) { return f.epoch_t_ns; })) {
    std::vector<double> d;
    for (const auto& f : rec.gnss) d.push_back(seconds(f.t_ns - *f.epoch_t_ns));
    log_note = "; the log's epochs say " + fmt_num(*median(d), 4) + " s";
  }
  const bool log_epochs = !settings.latency_s && settings.latency_mode == LatencyMode::kLog &&
                          std::all_of(rec.gnss.begin(), rec.gnss.end(), [](const auto& f) { return f.epoch_t_ns; });
  double latency = settings.latency_s.value_or(0.0);
  if (settings.latency_s) {
    st.latency_source = LatencySource::kSetting;
    st.latency_note = "--gnss-latency" + log_note;
  } else if (log_epochs) {
    std::vector<double> d;
    for (const auto& f : rec.gnss) d.push_back(seconds(f.t_ns - *f.epoch_t_ns));
    latency = *median(d);
    std::sort(d.begin(), d.end());
    st.latency_source = LatencySource::kLog;
    st.latency_note = "the fixes' UTC stamps against the log clock: median " + fmt_num(latency, 4) + " s, range " +
                      fmt_num(d.front(), 4) + " to " + fmt_num(d.back(), 4) + " s";
  }

  // The start: the first fix with a course (moving start), else the static alignment.
  GnssStats scratch;
  const auto first_fixes = enu_fixes(rec, enu, settings, log_epochs, latency, scratch);
  if (first_fixes.empty()) throw NoResult("no GNSS fix lies in the IMU's span (outside it or in outages)");
  imu::PositionerSettings ps = positioner;
  ps.ins.gravity = st.gravity_mps2;
  if (settings.earth_rotation) ps.ins.earth_rate_world = enu.earth_rate_enu();
  ps.zupt = settings.zupt && ps.zupt;
  ps.zupt_force_s = std::numeric_limits<double>::infinity();  // a smooth cruise can look like rest
  imu::Recording run_rec;
  run_rec.source = rec.source;
  run_rec.format = rec.format;
  run_rec.noise = rec.noise;
  run_rec.t_body_sensor = rec.t_body_sensor;
  std::size_t start = 0;
  const auto moving =
      std::find_if(first_fixes.begin(), first_fixes.end(), [](const EnuFix& f) { return f.has_velocity; });
  const bool moving_start = moving != first_fixes.end() && seconds(moving->epoch_ns - rec.imu.front().t_ns) < 30.0;
  if (moving_start) {
    while (start < rec.imu.size() && rec.imu[start].t_ns < moving->epoch_ns) ++start;
    // The body's up: the mean specific force over 0.5 s, less the forward acceleration the next
    // fixes show.
    Vector3d f_sum = Vector3d::Zero();
    std::size_t n = 0;
    for (std::size_t i = start; i < rec.imu.size() && rec.imu[i].t_ns - rec.imu[start].t_ns < 500'000'000; ++i, ++n) {
      f_sum += rec.imu[i].accel_mps2;
    }
    Vector3d up = f_sum / static_cast<double>(std::max<std::size_t>(1, n));
    const auto next = std::find_if(moving + 1, first_fixes.end(), [&](const EnuFix& f) {
      return f.has_velocity && f.epoch_ns - moving->epoch_ns >= 400'000'000;
    });
    if (next != first_fixes.end()) {
      const double a_fwd = (next->v_en.norm() - moving->v_en.norm()) / seconds(next->epoch_ns - moving->epoch_ns);
      up -= a_fwd * Vector3d::UnitX();
    }
    imu::NavState x0;
    x0.q = attitude_from(up, moving->v_en.normalized());
    x0.v = Vector3d(moving->v_en.x(), moving->v_en.y(), 0.0);
    x0.p = moving->p - x0.q * settings.lever_arm_m;
    ps.initial_state = x0;
    ps.ins.init_sigma_position = moving->sigma_h;
    ps.ins.init_sigma_velocity = std::max(ps.ins.init_sigma_velocity, 0.5);
    ps.ins.init_sigma_tilt_rad = std::max(ps.ins.init_sigma_tilt_rad, 0.03);
    ps.ins.init_sigma_yaw_rad = std::max(ps.ins.init_sigma_yaw_rad, 0.1);
    st.initialisation = "moving: position and velocity from the fix at " +
                        fmt_num(seconds(moving->epoch_ns - rec.imu.front().t_ns), 3) +
                        " s, yaw from its course (the body's x axis as the direction of travel), tilt from the "
                        "accelerometer";
  } else {
    ps.ins.init_sigma_position = 100.0;  // the static alignment starts at the origin; the fixes place it
    st.initialisation = "static alignment at the start; position from the first fixes";
  }
  st.start_t_s = seconds(rec.imu[std::min(start, rec.imu.size() - 1)].t_ns - rec.imu.front().t_ns);
  if (rec.imu.size() - start < 2) throw NoResult("the first usable GNSS fix is at the end of the IMU data");
  run_rec.imu.assign(rec.imu.begin() + static_cast<std::ptrdiff_t>(start), rec.imu.end());
  for (const auto& m : rec.mag) {
    if (m.t_ns >= run_rec.imu.front().t_ns) run_rec.mag.push_back(m);
  }
  run_rec.speed = rec.speed;

  // A pass with the fixes alone (no vehicle updates), run at most once: the travel axis and the
  // velocity delay from the acceleration are read from it.
  std::optional<Pass> bare;
  const auto bare_pass = [&]() -> const Pass& {
    if (!bare) bare = run_pass(run_rec, first_fixes, ps, settings, SpeedAiding{}, false, {});
    return *bare;
  };
  // Vehicle speed: the travel axis from a pass without it, the scale from the GNSS speeds.
  SpeedAiding speed;
  const bool vehicle = settings.nhc.value_or(rec.speed.size() >= 2);
  if ((settings.use_speed && rec.speed.size() >= 2) || vehicle) {
    const Pass& p0 = bare_pass();
    speed.on = settings.use_speed && rec.speed.size() >= 2;
    speed.nhc = vehicle;
    speed.axis = travel_axis(p0.trajectory);
    speed.scale = speed_scale(rec, latency);
  }
  st.speed_scale = speed.scale;
  st.travel_axis_body = speed.axis;

  // Latency, in two parts (a receiver's velocity may lag its position: comma2k19's u-blox speed
  // does, docs/gnss.md). The velocity's delay: the fixes' speed against the vehicle speed, else
  // their velocity changes against the IMU's acceleration (neither is delayed). The position's:
  // the delay whose position innovations are smallest, the velocities moved by the difference.
  double velocity_latency = latency;
  const bool estimate = !settings.latency_s && !log_epochs;
  std::string velocity_note;
  if (estimate) {
    std::optional<std::pair<double, double>> v_lag;
    if (settings.use_speed) {
      double scale = 1.0;
      v_lag = latency_from_speed(rec.speed, rec.gnss, std::max(settings.min_course_speed_mps, 1.0),
                                 settings.latency_search_max_s, &scale);
      if (v_lag) {
        velocity_note = "the fixes' ground speed against the vehicle speed";
        if (speed.on) speed.scale = st.speed_scale = scale;  // fitted at the delay, not at arrival
      }
    }
    if (!v_lag) {
      const Pass& p0 = bare_pass();
      v_lag = latency_from_acceleration(run_rec, p0.trajectory, ps.frame, rec.gnss, st.gravity_mps2,
                                        settings.min_course_speed_mps, settings.latency_search_max_s);
      if (v_lag) velocity_note = "the fixes' velocity changes against the IMU's acceleration";
    }
    if (v_lag) velocity_latency = v_lag->first;
    const auto nis_at = [&](double lat) {
      GnssStats tmp;
      const double extra = v_lag ? velocity_latency - lat : 0.0;
      const Pass p =
          run_pass(run_rec, enu_fixes(rec, enu, settings, false, lat, tmp, extra), ps, settings, speed, false, {});
      return p.nis_n ? p.nis_sum / static_cast<double>(p.nis_n) : std::numeric_limits<double>::infinity();
    };
    // With a velocity delay, the position's is searched from 0.2 s before it to 0.05 s after it (a
    // receiver's position does not lag its velocity; the likelihood is flat far from the truth).
    const double from = v_lag ? std::max(0.0, velocity_latency - 0.2) : 0.0;
    const double to =
        v_lag ? std::min(settings.latency_search_max_s, velocity_latency + 0.05) : settings.latency_search_max_s;
    double best = from, best_nis = std::numeric_limits<double>::infinity();
    for (double lat = from; lat <= to + 1e-9; lat += 0.05) {
      const double v = nis_at(lat);
      if (v < best_nis) best_nis = v, best = lat;
    }
    const double lo = std::max(from, best - 0.05), hi = std::min(to, best + 0.05);
    for (double lat = lo; lat <= hi + 1e-9; lat += 0.005) {
      const double v = nis_at(lat);
      if (v < best_nis) best_nis = v, best = lat;
    }
    latency = best;
    if (!v_lag) velocity_latency = latency;
    st.latency_source = LatencySource::kEstimated;
    st.latency_note =
        "position: the delay in [" + fmt_num(from, 3) + ", " + fmt_num(to, 3) +
        "] s with the most likely position innovations (mean -log L " + fmt_num(best_nis, 3) + "); velocity: " +
        (v_lag ? fmt_num(velocity_latency, 4) + " s from " + velocity_note : std::string("the same")) + log_note;
  }
  st.velocity_latency_s = velocity_latency;
  st.latency_s = latency;

  GnssStats counts;
  const auto fixes = enu_fixes(rec, enu, settings, log_epochs, latency, counts, velocity_latency - latency);
  Pass pass = run_pass(run_rec, fixes, ps, settings, speed, smooth, progress);
  st.used = pass.counts.used;
  st.rejected_gate = pass.counts.rejected_gate;
  st.gaps = pass.counts.gaps;
  st.longest_gap_s = pass.counts.longest_gap_s;
  st.velocity_updates = pass.counts.velocity_updates;
  st.speed_updates = pass.counts.speed_updates;
  st.in_outage = counts.in_outage;
  st.outside_span = counts.outside_span;
  out.trajectory = std::move(pass.trajectory);
  out.sigma = std::move(pass.sigma);
  // Every fix as the run treated it (matched to the used ones by its epoch).
  std::sort(pass.used_epochs.begin(), pass.used_epochs.end());
  for (const auto& f : rec.gnss) {
    const std::int64_t epoch =
        log_epochs && f.epoch_t_ns ? *f.epoch_t_ns : f.t_ns - static_cast<std::int64_t>(std::llround(latency * 1e9));
    out.fixes.push_back({f.t_ns, enu.enu_from_geodetic(f.position),
                         std::binary_search(pass.used_epochs.begin(), pass.used_epochs.end(), epoch)});
  }
  return out;
}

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
