/// @file
/// @brief GNSS/INS fusion (docs/gnss.md).
#include "nav4d/gnss/gnss_inertial.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <fstream>
#include <functional>
#include <limits>

#include "latency.hpp"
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

using detail::latency_from_acceleration;
using detail::latency_from_speed;
using detail::seconds;
using detail::speed_scale;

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

}  // namespace nav4d::gnss
