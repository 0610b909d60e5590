/// @file
/// @brief Walk simulator: analytic speed, heading-rate, stairs and gait profiles integrated on a
/// 10x finer grid; IMU readings are the exact derivatives plus the noise model.
#include "nav4d/sim/walk_simulator.hpp"

#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "nav4d/core/check.hpp"
#include "nav4d/core/error.hpp"
#include "nav4d/core/format.hpp"
#include "nav4d/core/memory.hpp"

namespace nav4d::sim {
namespace {

/// A walking segment between two stops.
struct Segment {
  double t0;
  double t1;
  double cruise;
  double slope;  // stairs rise over run (0 on flat ground)
  struct Turn {
    double start;
    double length;
    double angle;
  };
  std::vector<Turn> turns;
};

/// Speed envelope in [0, 1] with its first two derivatives: cosine ramps at both ends.
struct Env {
  double e;
  double de;
  double dde;
};

Env envelope(const Segment& s, double t, double ramp) {
  if (t <= s.t0 || t >= s.t1) return {0, 0, 0};
  const double len = s.t1 - s.t0;
  const double r = std::min(ramp, len / 2);
  const double w = M_PI / r;
  double u = t - s.t0;
  double sign = 1.0;
  if (t > s.t1 - r) {
    u = s.t1 - t;
    sign = -1.0;
  } else if (u >= r) {
    return {1, 0, 0};
  }
  return {0.5 * (1 - std::cos(w * u)), sign * 0.5 * w * std::sin(w * u), 0.5 * w * w * std::cos(w * u)};
}

/// Heading rate of a segment's turns (sin^2 bumps integrating to each turn's angle).
double yaw_rate(const Segment& s, double t) {
  double r = 0.0;
  for (const auto& turn : s.turns) {
    const double u = t - turn.start;
    if (u > 0 && u < turn.length) {
      r += turn.angle / turn.length * 2.0 * std::pow(std::sin(M_PI * u / turn.length), 2);
    }
  }
  return r;
}

}  // namespace

void WalkSettings::validate() const {
  require_positive("duration_s", duration_s);
  require_positive("imu_rate_hz", imu_rate_hz);
  require_positive("mag_rate_hz", mag_rate_hz);
  // Checked before allocating: each sample with its truth takes about 200 bytes.
  constexpr double kMaxSamples = 5e7;  // 2.9 days at 200 Hz, about 10 GB
  if (duration_s * imu_rate_hz > kMaxSamples) {
    throw InvalidArgument("duration_s = " + fmt_num(duration_s) + " s at " + fmt_num(imu_rate_hz) + " Hz is " +
                          fmt_num(duration_s * imu_rate_hz) + " samples: the simulator holds at most 5e7 (" +
                          fmt_num(kMaxSamples / imu_rate_hz) + " s at this rate)");
  }
  require_non_negative("initial_rest_s", initial_rest_s);
  require_positive("cruise_min_mps", cruise_min_mps);
  require_positive("cruise_max_mps", cruise_max_mps);
  if (cruise_max_mps < cruise_min_mps) {
    throw InvalidArgument("cruise_max_mps must be >= cruise_min_mps");
  }
  require_positive("move_min_s", move_min_s);
  require_positive("move_max_s", move_max_s);
  require_positive("stop_min_s", stop_min_s);
  require_positive("stop_max_s", stop_max_s);
  require_positive("ramp_s", ramp_s);
  require_in_range("stairs_probability", stairs_probability, 0.0, 1.0);
  require_non_negative("stairs_slope", stairs_slope);
  require_non_negative("bob_amplitude_m", bob_amplitude_m);
  require_positive("step_hz", step_hz);
  require_non_negative("sway_amplitude_rad", sway_amplitude_rad);
  require_non_negative("gyro_bias_sigma", gyro_bias_sigma);
  require_non_negative("accel_bias_sigma", accel_bias_sigma);
  noise.validate();
  if (mag_rate_hz > imu_rate_hz) throw InvalidArgument("mag_rate_hz must be <= imu_rate_hz");
}

/// The walk's generator: the schedule drawn up front (a few numbers per segment), the samples
/// made on demand, chunk by chunk, from the state of the integration.
struct WalkSource::Impl {
  WalkSettings cfg;
  double chunk_s;
  std::mt19937_64 rng;
  std::uniform_real_distribution<double> uni{0.0, 1.0};
  std::normal_distribution<double> gauss{0.0, 1.0};
  std::vector<Segment> segs;
  imu::Recording info;
  static constexpr int kSub = 10;
  double dt_imu = 0, h = 0, w_step = 0, w_sway = 0;
  std::size_t n_imu = 0, n_fine = 0, i = 0;
  int mag_every = 1;
  static constexpr std::int64_t kT0Ns = 1'000'000'000'000LL;
  Eigen::Vector3d g_w{0, 0, -9.80665};
  Eigen::Vector3d bg, ba;
  double heading = 0;
  Eigen::Vector2d ph{0, 0};
  double z_lin = 0.0;  // integral of the stairs climb rate
  double sg = 0, sa = 0, sbg = 0, sba = 0;
  std::size_t seg_i = 0;
  bool done = false;

  double u(double a, double b) { return a + (b - a) * uni(rng); }
  /// Three normal draws, z first: the order GCC gave the walks of the first releases (the
  /// arguments of a constructor call are evaluated in an unspecified order), now fixed for every
  /// compiler, so that a seed is the same walk everywhere.
  Eigen::Vector3d randn3() {
    const double z = gauss(rng);
    const double y = gauss(rng);
    const double x = gauss(rng);
    return {x, y, z};
  }

  Impl(const WalkSettings& settings, double chunk) : cfg(settings), chunk_s(chunk), rng(settings.seed) {
    // Schedule of walking segments separated by stops.
    double t = cfg.initial_rest_s;
    while (t < cfg.duration_s - 1.0) {
      Segment sg_;
      sg_.t0 = t;
      sg_.t1 = std::min(t + u(cfg.move_min_s, cfg.move_max_s), cfg.duration_s - 1.0);
      sg_.cruise = u(cfg.cruise_min_mps, cfg.cruise_max_mps);
      sg_.slope = uni(rng) < cfg.stairs_probability ? (uni(rng) < 0.5 ? 1 : -1) * cfg.stairs_slope : 0;
      // Turns inside the cruise part.
      double tt = sg_.t0 + cfg.ramp_s + u(0.0, 2.0);
      while (tt + 2.0 < sg_.t1 - cfg.ramp_s) {
        const double len = u(2.0, 4.0);
        if (tt + len > sg_.t1 - cfg.ramp_s) break;
        sg_.turns.push_back({tt, len, u(-cfg.max_turn_rad, cfg.max_turn_rad)});
        tt += len + u(1.0, 4.0);
      }
      segs.push_back(sg_);
      t = sg_.t1 + u(cfg.stop_min_s, cfg.stop_max_s);
    }
    dt_imu = 1.0 / cfg.imu_rate_hz;
    h = dt_imu / kSub;
    n_imu = static_cast<std::size_t>(std::floor(cfg.duration_s * cfg.imu_rate_hz)) + 1;
    n_fine = (n_imu - 1) * static_cast<std::size_t>(kSub);
    mag_every = std::max(1, static_cast<int>(std::lround(cfg.imu_rate_hz / cfg.mag_rate_hz)) * kSub);
    w_step = 2.0 * M_PI * cfg.step_hz;
    w_sway = M_PI * cfg.step_hz;
    info.format = imu::RecordingFormat::kSimulated;
    info.truth_frame = WorldFrame::kEnu;
    info.source = "simulated walk (seed " + std::to_string(cfg.seed) + ", " + fmt_num(cfg.duration_s) + " s)";
    info.noise = cfg.noise;
    bg = cfg.gyro_bias_sigma * randn3();
    ba = cfg.accel_bias_sigma * randn3();
    heading = u(-M_PI, M_PI);
    sg = cfg.noise.gyro_noise_density / std::sqrt(dt_imu);
    sa = cfg.noise.accel_noise_density / std::sqrt(dt_imu);
    sbg = cfg.noise.gyro_random_walk * std::sqrt(dt_imu);
    sba = cfg.noise.accel_random_walk * std::sqrt(dt_imu);
  }

  // The walk's plan (speed, heading rate) is needed on the fine grid; the body's bob and sway
  // only at the IMU and magnetometer ticks.
  struct Motion {
    Env e;
    double speed;
    double dspeed;
    double rate;
    double slope;
  };
  Motion motion(double tk) {
    while (seg_i + 1 < segs.size() && tk >= segs[seg_i].t1 && tk >= segs[seg_i + 1].t0) ++seg_i;
    Motion m{{0, 0, 0}, 0, 0, 0, 0};
    if (segs.empty()) return m;
    const Segment& s = segs[seg_i];
    m.e = envelope(s, tk, cfg.ramp_s);
    m.speed = s.cruise * m.e.e;
    m.dspeed = s.cruise * m.e.de;
    m.rate = m.e.e > 0 ? yaw_rate(s, tk) : 0.0;
    m.slope = s.slope;
    return m;
  }
  struct Kin {
    double vz;
    double az;
    double bob;
    double roll, droll, pitch, dpitch;
  };
  [[nodiscard]] Kin kin(double tk, const Motion& m) const {
    const Env& e = m.e;
    Kin k{0, 0, 0, 0, 0, 0, 0};
    const double a = cfg.bob_amplitude_m;
    const double sn = std::sin(w_step * tk);
    const double cs = std::cos(w_step * tk);
    k.bob = a * e.e * sn;
    k.vz = m.slope * m.speed + a * (e.de * sn + e.e * w_step * cs);
    k.az = m.slope * m.dspeed + a * (e.dde * sn + 2 * e.de * w_step * cs - e.e * w_step * w_step * sn);
    // Sway: roll at half the step frequency, pitch at the step frequency.
    const double r = cfg.sway_amplitude_rad;
    const double s_sw = std::sin(w_sway * tk);
    const double c_sw = std::cos(w_sway * tk);
    const double s_st = std::sin(w_step * tk + 0.5);
    const double c_st = std::cos(w_step * tk + 0.5);
    k.roll = r * e.e * s_sw;
    k.droll = r * (e.de * s_sw + e.e * w_sway * c_sw);
    k.pitch = 0.5 * r * e.e * s_st;
    k.dpitch = 0.5 * r * (e.de * s_st + e.e * w_step * c_st);
    return k;
  }

  /// Generates the fine-grid steps up to (and including) the IMU tick `last_tick`.
  void generate(std::size_t last_fine, imu::Recording& rec) {
    for (; i <= last_fine; ++i) {
      const double tk = static_cast<double>(i) * h;
      const Motion m = motion(tk);
      const bool imu_tick = i % static_cast<std::size_t>(kSub) == 0;
      const bool mag_tick = cfg.with_mag && i % static_cast<std::size_t>(mag_every) == 3;
      if (imu_tick || mag_tick) {
        const Kin k = kin(tk, m);
        const Eigen::Matrix3d r =
            (Eigen::AngleAxisd(heading, Eigen::Vector3d::UnitZ()) *
             Eigen::AngleAxisd(k.pitch, Eigen::Vector3d::UnitY()) * Eigen::AngleAxisd(k.roll, Eigen::Vector3d::UnitX()))
                .toRotationMatrix();
        const std::int64_t t_ns = kT0Ns + static_cast<std::int64_t>(std::llround(tk * 1e9));
        if (imu_tick) {
          const Eigen::Vector2d dir(std::cos(heading), std::sin(heading));
          const Eigen::Vector2d nor(-dir.y(), dir.x());
          const Eigen::Vector2d a_h = m.dspeed * dir + m.speed * m.rate * nor;
          const Eigen::Vector3d a_w(a_h.x(), a_h.y(), k.az);
          const Eigen::Vector3d v_w(m.speed * dir.x(), m.speed * dir.y(), k.vz);
          const double sp = std::sin(k.pitch);
          const double cp = std::cos(k.pitch);
          const double sr = std::sin(k.roll);
          const double cr = std::cos(k.roll);
          const Eigen::Vector3d w_b(k.droll - m.rate * sp, k.dpitch * cr + m.rate * cp * sr,
                                    -k.dpitch * sr + m.rate * cp * cr);
          imu::ImuSample s;
          s.t_ns = t_ns;
          s.gyro_radps = w_b + bg + sg * randn3();
          s.accel_mps2 = r.transpose() * (a_w - g_w) + ba + sa * randn3();
          rec.imu.push_back(s);
          imu::TruthSample gt;
          gt.t_ns = t_ns;
          gt.p_world = Eigen::Vector3d(ph.x(), ph.y(), z_lin + k.bob);
          gt.q_world_body = Eigen::Quaterniond(r).normalized();
          gt.v_world = v_w;
          gt.gyro_bias = bg;
          gt.accel_bias = ba;
          rec.truth.push_back(gt);
          bg += sbg * randn3();
          ba += sba * randn3();
        }
        if (mag_tick) {
          rec.mag.push_back({t_ns, r.transpose() * cfg.mag_field_enu_ut + cfg.noise.mag_noise_ut * randn3()});
        }
      }
      if (i == n_fine) {
        done = true;
        ++i;
        return;
      }
      // Midpoint rule on the fine grid for heading, horizontal position and stairs height.
      const Motion mm = motion(tk + 0.5 * h);
      const double heading_mid = heading + 0.5 * h * m.rate;
      const Eigen::Vector2d dir_mid(std::cos(heading_mid), std::sin(heading_mid));
      ph += h * mm.speed * dir_mid;
      heading += h * mm.rate;
      z_lin += h * mm.slope * mm.speed;
    }
  }
};

WalkSource::WalkSource(const WalkSettings& settings, double chunk_s) {
  settings.validate();
  if (!(chunk_s > 0)) throw InvalidArgument("chunk_s must be > 0, got " + fmt_num(chunk_s));
  impl_ = std::make_unique<Impl>(settings, chunk_s);
}

WalkSource::~WalkSource() = default;

bool WalkSource::next(imu::Recording& chunk) {
  chunk.imu.clear();
  chunk.mag.clear();
  chunk.truth.clear();
  Impl& w = *impl_;
  if (w.done) return false;
  // Whole IMU periods per chunk; the last chunk ends at the walk's last sample.
  const double ticks = std::floor(w.chunk_s * w.cfg.imu_rate_hz);
  const std::size_t first_tick = w.i / static_cast<std::size_t>(Impl::kSub);
  const std::size_t remaining = w.n_imu - first_tick;
  const std::size_t n =
      ticks >= static_cast<double>(remaining) ? remaining : std::max<std::size_t>(1, static_cast<std::size_t>(ticks));
  reserve_large(chunk.imu, n);
  reserve_large(chunk.truth, n);
  // Ends just before the next chunk's first IMU tick (the fine steps in between belong here).
  const std::size_t last_fine =
      first_tick + n >= w.n_imu ? w.n_fine : (first_tick + n) * static_cast<std::size_t>(Impl::kSub) - 1;
  w.generate(last_fine, chunk);
  return !chunk.imu.empty();
}

const imu::Recording& WalkSource::info() const { return impl_->info; }

double WalkSource::progress() const {
  return impl_->n_fine == 0 ? 1.0 : std::min(1.0, static_cast<double>(impl_->i) / static_cast<double>(impl_->n_fine));
}

imu::Recording simulate_walk(const WalkSettings& cfg) {
  WalkSource source(cfg, std::numeric_limits<double>::infinity());
  return imu::read_all(source);
}

}  // namespace nav4d::sim
