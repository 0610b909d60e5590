/// @file
/// @brief Sensor-based 4D positioning pipeline (paper Section "Design of Sensor based
/// 4D-Navigation"; docs/equations.md).
#include "nav4d/imu/positioner4d.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <sstream>

#include "nav4d/core/check.hpp"
#include "nav4d/core/error.hpp"
#include "nav4d/core/format.hpp"
#include "nav4d/core/memory.hpp"
#include "nav4d/spacetime/lorentz.hpp"

namespace nav4d::imu {
namespace {

constexpr double kClampBeta = 1.0 - 1e-6;

}  // namespace

void PositionerSettings::validate() const {
  ins.validate();
  stationary.validate();
  spacetime::require_valid_c(c);
  require_positive("align_s", align_s);
  if (cov_block < 1 || cov_block > 1000) {
    throw InvalidArgument("cov_block = " + std::to_string(cov_block) + " must be in [1, 1000]");
  }
  require_positive("gravity_sigma_mps2", gravity_sigma_mps2);
  require_positive("gravity_tau_s", gravity_tau_s);
  if (!(accel_reject_mps2 > 0)) {
    throw InvalidArgument("accel_reject_mps2 = " + std::to_string(accel_reject_mps2) +
                          " must be > 0 (infinity: keep all)");
  }
  if (!(ins_gravity_after_unaided_s >= 0)) {
    throw InvalidArgument("ins_gravity_after_unaided_s = " + std::to_string(ins_gravity_after_unaided_s) +
                          " must be >= 0 (infinity: never)");
  }
  if (!(zupt_force_s > 0)) {
    throw InvalidArgument("zupt_force_s = " + std::to_string(zupt_force_s) + " must be > 0 (infinity: never)");
  }
  if (!(max_gap_s > 0)) {
    throw InvalidArgument("max_gap_s = " + fmt_num(max_gap_s) +
                          " must be > 0 s (infinity: integrate across every gap)");
  }
  require_positive("gap_speed_sigma_mps", gap_speed_sigma_mps);
}

PositionerSettings foot_mounted_settings(PositionerSettings base) {
  base.stationary.window_s = 0.05;
  base.stationary.hold_in = 2;
  base.stationary.sigma_accel = 0.3;
  base.stationary.sigma_gyro = 0.1;
  return base;
}

// ---------------------------------------------------------------------------------------------
Pose4DBuilder::Pose4DBuilder(const PositionerSettings& settings)
    : s_(settings),
      r_frame_enu_(rotation_from_enu(settings.frame)),
      q_frame_enu_(r_frame_enu_),
      frame_is_enu_(r_frame_enu_.isIdentity(0.0)) {}

Pose4D Pose4DBuilder::next(const NavState& x, std::uint32_t flags, double rest_statistic) {
  Pose4D out;
  next(x, flags, rest_statistic, out);
  return out;
}

void Pose4DBuilder::next(const NavState& x, std::uint32_t flags, double rest_statistic, Pose4D& out) {
  out.t_ns = x.t_ns;
  out.flags = flags;
  out.rest_statistic = rest_statistic;
  if (frame_is_enu_) {
    out.p = x.p;
    out.v = x.v;
    out.q_world_body = x.q;  // the filter keeps it unit
  } else {
    out.p = r_frame_enu_ * x.p;
    out.v = r_frame_enu_ * x.v;
    out.q_world_body = (q_frame_enu_ * x.q).normalized();
  }
  out.speed = out.v.norm();
  if (first_) {
    first_ = false;
    t0_ns_ = x.t_ns;
    prev_p_ = out.p;
    prev_speed_ = out.speed;
  }
  // Gamma of the previous step's velocity (the paper's design section, tau_{n-1}).
  double prev_speed = prev_speed_;
  if (!std::isfinite(prev_speed)) {
    throw InvalidArgument(
        "estimated velocity is not finite at t = " + fmt_num(static_cast<double>(x.t_ns - t0_ns_) * 1e-9) + " s");
  }
  if (prev_speed >= s_.c) {
    if (s_.superluminal == SuperluminalPolicy::kError) {
      const double t_s = static_cast<double>(x.t_ns - t0_ns_) * 1e-9;
      throw SuperluminalError("at t = " + fmt_num(std::round(t_s * 1e4) / 1e4) + " s the estimated speed |v| = " +
                                  fmt_num(prev_speed) + " m/s reached c = " + fmt_num(s_.c) +
                                  " m/s, where the Lorentz factor is undefined; choose a larger c (--c, e.g. --c " +
                                  fmt_num(spacetime::kSpeedOfLightSI) + ") or --superluminal clamp",
                              prev_speed, s_.c);
    }
    out.flags |= kFlagSuperluminal;
    prev_speed = kClampBeta * s_.c;
  }
  out.gamma = spacetime::lorentz_factor(prev_speed, s_.c);
  out.tau = s_.tau == spacetime::TauReading::kGamma ? out.gamma : spacetime::lorentz_factor_minus_one(prev_speed, s_.c);
  // Eq. (8): T_zeta = tau * |Delta T| with Delta T this step's 3D translation.
  out.t_zeta = spacetime::temporal_translation(out.tau, out.p - prev_p_);
  zeta_temporal_ += out.t_zeta;
  out.zeta_temporal = zeta_temporal_;
  out.zeta = s_.c * static_cast<double>(x.t_ns - t0_ns_) * 1e-9;
  if (!std::isfinite(out.zeta)) [[unlikely]] {
    throw InvalidArgument("c = " + fmt_num(s_.c) + " m/s makes zeta = c t infinite at t = " +
                          fmt_num(static_cast<double>(x.t_ns - t0_ns_) * 1e-9) +
                          " s: choose a c whose product with the recording's duration is finite (SI: 299792458)");
  }
  // Eq. (10): angles from the integrated orientation; Eq. (11): shifted angles.
  const Eigen::Vector3d ypr = spacetime::yaw_pitch_roll(out.q_world_body);
  const Eigen::Vector3d shifted = spacetime::temporal_shifted_angles(ypr, out.tau);
  out.angles = {ypr(0), ypr(1), ypr(2), shifted(0), shifted(1), shifted(2)};
  prev_p_ = out.p;
  prev_speed_ = out.speed;
}

// ---------------------------------------------------------------------------------------------
Positioner4D::Positioner4D(const PositionerSettings& settings, double rate_hz, std::optional<ImuNoise> noise)
    : s_(settings), rate_hz_(rate_hz), noise_(std::move(noise)), builder_(settings) {
  s_.validate();
  require_positive("IMU rate_hz", rate_hz);
  stats_.imu_rate_hz = rate_hz;
  if (s_.mode == EstimatorMode::kAhrs) s_.ins.integrate_translation = false;
}

void Positioner4D::push_imu(const ImuSample& s) {
  if (!s.gyro_radps.allFinite() || !s.accel_mps2.allFinite()) {
    throw InvalidArgument("IMU sample at t_ns = " + std::to_string(s.t_ns) + " has a non-finite component");
  }
  if (have_last_ && s.t_ns <= last_t_ns_) {
    throw InvalidArgument("IMU timestamps must increase strictly: t_ns = " + std::to_string(s.t_ns) + " after " +
                          std::to_string(last_t_ns_));
  }
  last_t_ns_ = s.t_ns;
  have_last_ = true;
  ++stats_.imu_samples;
  if (!aligned_) {
    align_buf_.push_back(s);
    if (static_cast<double>(s.t_ns - align_buf_.front().t_ns) * 1e-9 >= s_.align_s) align();
    return;
  }
  process(s);
}

void Positioner4D::push_mag(const MagSample& m) {
  if (!m.field_ut.allFinite()) {
    throw InvalidArgument("magnetometer sample at t_ns = " + std::to_string(m.t_ns) + " has a non-finite component");
  }
  ++stats_.mag_samples;
  stats_.mag_available = true;
  if (!aligned_) {
    align_mag_.push_back(m);
  } else {
    mag_queue_.push_back(m);
  }
}

void Positioner4D::push_aiding(std::int64_t t_ns, AidingFn fn) {
  if (!fn) throw InvalidArgument("push_aiding: empty measurement function");
  if (!aiding_.empty() && t_ns < aiding_.back().first) {
    throw InvalidArgument("aiding measurements must come in time order: t_ns = " + std::to_string(t_ns) + " after " +
                          std::to_string(aiding_.back().first));
  }
  aiding_.emplace_back(t_ns, std::move(fn));
}

void Positioner4D::finish() {
  if (!aligned_ && !align_buf_.empty()) align();
}

std::size_t Positioner4D::drain(std::vector<Pose4D>& out) {
  const std::size_t n = out_.size();
  if (out.empty()) {
    out.swap(out_);
  } else {
    out.insert(out.end(), out_.begin(), out_.end());
  }
  out_.clear();
  return n;
}

void Positioner4D::reserve_output(std::size_t n) { reserve_large(out_, out_.size() + n); }

void Positioner4D::align() {
  aligned_ = true;
  const StartWindow w = start_window(align_buf_);
  const Eigen::Vector3d a0 = w.mean_accel;
  const Eigen::Vector3d w0 = w.mean_gyro;
  stats_.align_accel_std = w.accel_std;
  stats_.align_gyro_std = w.gyro_std;
  stats_.align_stationary = w.steady(s_.ins.gravity);
  if (!stats_.align_stationary && !s_.initial_state && s_.mode == EstimatorMode::kIns) {
    stats_.warnings.push_back("the recording does not start at rest (accelerometer std " + fmt_num(w.accel_std, 3) +
                              " m/s^2, gyro std " + fmt_num(w.gyro_std, 3) + " rad/s over the first " +
                              fmt_num(s_.align_s) +
                              " s): the initial attitude is uncertain and the position may drift far; start the "
                              "recording at rest, or give a reference (cameras, GNSS)");
  }

  InsSettings ins = s_.ins;
  if (noise_) {
    ins.noise = *noise_;
    stats_.noise_source = "recording";
  } else if (stats_.align_stationary && align_buf_.size() >= 20) {
    const double sq = std::sqrt(rate_hz_);
    ins.noise.accel_noise_density = std::max(stats_.align_accel_std / sq, 1e-4);
    ins.noise.gyro_noise_density = std::max(stats_.align_gyro_std / sq, 1e-5);
    stats_.noise_source = "alignment window";
  } else {
    stats_.noise_source = "default";
  }
  filter_ = std::make_unique<InsFilter>(ins);
  gravity_norm_ = a0.norm();

  NavState x0;
  x0.t_ns = align_buf_.front().t_ns;
  const Eigen::Vector3d up = a0.normalized();
  const double roll = std::atan2(up.y(), up.z());
  const double pitch = std::atan2(-up.x(), std::hypot(up.y(), up.z()));
  double yaw = 0.0;
  const Eigen::Matrix3d tilt =
      (Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) * Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
          .toRotationMatrix();
  std::optional<Eigen::Vector3d> m0;
  if (s_.use_mag && !align_mag_.empty()) {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    for (const auto& m : align_mag_) sum += m.field_ut;
    m0 = sum / static_cast<double>(align_mag_.size());
    const Eigen::Vector3d h = tilt * *m0;
    // World y is magnetic north: yaw = heading(north) - heading(h) = pi/2 - atan2(h_y, h_x).
    yaw = M_PI / 2 - std::atan2(h.y(), h.x());
  }
  const Eigen::Matrix3d r0 = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix() * tilt;
  x0.q = Eigen::Quaterniond(r0).normalized();
  // The window's mean rate and force are biases only at rest (steady and not turning): a start in
  // motion (a phone walk, a vehicle under way) would take its turning for a gyro bias and drift by
  // it from then on.
  if (w.at_rest(s_.ins.gravity)) {
    x0.bg = w0;
    x0.ba = (a0.norm() - ins.gravity) * up;
  }
  if (s_.initial_state) {
    const std::int64_t t0 = x0.t_ns;
    x0 = *s_.initial_state;
    x0.t_ns = t0;
  }
  filter_->initialize(x0);
  if (m0) filter_->set_mag_reference(x0.q * *m0);
  for (const auto& m : align_mag_) mag_queue_.push_back(m);
  align_mag_.clear();

  const double sig_a =
      s_.stationary.sigma_accel > 0 ? s_.stationary.sigma_accel : ins.noise.accel_noise_density * std::sqrt(rate_hz_);
  const double sig_g =
      s_.stationary.sigma_gyro > 0 ? s_.stationary.sigma_gyro : ins.noise.gyro_noise_density * std::sqrt(rate_hz_);
  detector_ = std::make_unique<StationaryDetector>(s_.stationary, rate_hz_, sig_a, sig_g, ins.gravity);
  align_samples_left_ = align_buf_.size();
  for (const auto& s : align_buf_) process(s);
  align_buf_.clear();
  align_buf_.shrink_to_fit();
}

void Positioner4D::process(const ImuSample& s) {
  double dt = have_prev_processed_ ? static_cast<double>(s.t_ns - prev_processed_t_ns_) * 1e-9 : 0.0;
  prev_processed_t_ns_ = s.t_ns;
  const bool first = !have_prev_processed_;
  have_prev_processed_ = true;
  // A gap too long to dead-reckon across: not integrated; the velocity is reset at the block end.
  const double gap_s = dt > s_.max_gap_s ? dt : 0.0;
  if (gap_s > 0) {
    dt = 0.0;
    ++stats_.gaps_reset;
    stats_.longest_gap_reset_s = std::max(stats_.longest_gap_reset_s, gap_s);
  }
  if (!first) filter_->integrate(s, dt);
  // The test uses the filter's current bias estimates, so slowly drifting biases do not hide stops.
  const bool rest = detector_->push(s.accel_mps2 - filter_->state().ba, s.gyro_radps - filter_->state().bg);
  std::uint32_t flags = rest ? kFlagAtRest : 0u;
  if (align_samples_left_ > 0) {
    --align_samples_left_;
    flags |= kFlagAlignment;
  }
  if (rest) ++stats_.rest_samples;
  block_gyro_sum_ += s.gyro_radps * dt;
  block_acc_sum_ += s.accel_mps2 * dt;
  block_dt_ += dt;
  block_rest_ = block_rest_ && rest;
  while (!mag_queue_.empty() && mag_queue_.front().t_ns <= s.t_ns) {
    pending_mag_ = PendingMag{mag_queue_.front(), filter_->state().q};
    mag_queue_.pop_front();
  }
  if (first) block_rest_ = rest;
  // A block ends after cov_block samples, or early at the sample where the rest decision flips,
  // so that no stop loses its first or last block of zero-velocity updates.
  const bool transition = !first && rest != prev_rest_;
  prev_rest_ = rest;
  const bool aiding_due = !aiding_.empty() && aiding_.front().first <= s.t_ns;
  if ((++block_count_ >= s_.cov_block || transition || aiding_due || gap_s > 0) && !first) {
    filter_->propagate_covariance();
    if (gap_s > 0) filter_->reset_velocity(s_.gap_speed_sigma_mps, s_.gap_speed_sigma_mps * gap_s);
    SmootherLogEntry entry;
    if (keep_history_) {
      entry.prior = filter_->state();
      entry.p_prior = filter_->covariance();
      entry.phi = filter_->last_transition();
    }
    if (s_.zupt && block_rest_ && block_dt_ > 0) {
      if (s_.ins.integrate_translation) {
        // A stop whose every update the gate rejected for zupt_force_s is a real stop with a
        // large velocity error: accept it rather than lock the filter out.
        const bool force = rest_rejected_s_ >= s_.zupt_force_s;
        if (filter_->update_zero_velocity(force)) {
          flags |= kFlagZupt;
          unaided_s_ = 0.0;
          ++stats_.zupt_updates;
          if (force) ++stats_.zupt_forced;
          rest_rejected_s_ = 0.0;
        } else {
          ++stats_.zupt_rejected;
          rest_rejected_s_ += block_dt_;
        }
      }
      filter_->update_zero_rate(block_gyro_sum_ / block_dt_, block_dt_);
    } else {
      rest_rejected_s_ = 0.0;
    }
    unaided_s_ += block_dt_;
    if (s_.mode == EstimatorMode::kAhrs || (!block_rest_ && unaided_s_ >= s_.ins_gravity_after_unaided_s)) {
      // With a finite accel_reject_mps2, blocks whose mean specific force is that far from
      // gravity stay out of the low-pass (the default, infinity, keeps every block).
      const bool use =
          block_dt_ > 0 && (std::isinf(s_.accel_reject_mps2) ||
                            std::abs(filter_->gravity_span_mean().norm() - gravity_norm_) < s_.accel_reject_mps2);
      filter_->update_gravity_lowpass(s_.gravity_tau_s, s_.gravity_sigma_mps2, use);
      if (use) {
        ++stats_.gravity_updates;
      } else {
        flags |= kFlagAccelRejected;
        ++stats_.accel_rejected;
      }
    }
    if (s_.use_mag && pending_mag_) {
      const PendingMag& pm = *pending_mag_;
      // It stands for the magnetometer data since the previous heading update.
      const double span = have_mag_update_t_ ? static_cast<double>(pm.m.t_ns - last_mag_update_t_ns_) * 1e-9
                                             : s_.ins.mag_sigma_interval_s;
      last_mag_update_t_ns_ = pm.m.t_ns;
      have_mag_update_t_ = true;
      switch (filter_->update_mag_heading(pm.m.field_ut, &pm.q_world_body, std::clamp(span, 1e-4, 1.0))) {
        case MagDecision::kUsed:
          flags |= kFlagMagUsed;
          ++stats_.mag_used;
          break;
        case MagDecision::kNone: break;
        default: flags |= kFlagMagRejected; ++stats_.mag_rejected;
      }
    }
    pending_mag_.reset();
    while (!aiding_.empty() && aiding_.front().first <= s.t_ns) {
      const std::uint32_t f = aiding_.front().second(*filter_, s.t_ns);
      if (f & kVelocityAidingFlags) unaided_s_ = 0.0;
      flags |= f;
      aiding_.pop_front();
    }
    if (keep_history_) {
      entry.last_sample = sample_index_;
      entry.posterior = filter_->state();
      entry.p_posterior = filter_->covariance();
      log_.push_back(std::move(entry));
    }
    block_count_ = 0;
    block_gyro_sum_.setZero();
    block_acc_sum_.setZero();
    block_dt_ = 0.0;
    block_rest_ = true;
  }
  const NavState& x = filter_->state();
  if (keep_history_) {
    states_.push_back(x);
    flags_.push_back(flags);
    stats_hist_.push_back(detector_->statistic());
  }
  // Built in place in the output buffer (a Pose4D is 200 bytes); a throw leaves no half pose.
  Pose4D& pose = out_.emplace_back();
  try {
    builder_.next(x, flags, detector_->statistic(), pose);
  } catch (...) {
    out_.pop_back();
    throw;
  }
  if (pose.flags & kFlagSuperluminal) ++stats_.superluminal_clamped;
  ++sample_index_;
}

// ---------------------------------------------------------------------------------------------
namespace {

/// Rauch-Tung-Striebel pass over the error state; returns smoothed per-sample states.
std::vector<NavState> smooth_states(const std::vector<NavState>& fwd, const std::vector<SmootherLogEntry>& log) {
  std::vector<NavState> out = fwd;
  if (log.size() < 2) return out;
  const std::size_t k_n = log.size();
  std::vector<NavState> xs(k_n);
  xs[k_n - 1] = log[k_n - 1].posterior;
  const StateCov reg = StateCov::Identity() * 1e-15;
  for (std::size_t k = k_n - 1; k-- > 0;) {
    const StateCov& pp = log[k].p_posterior;
    const StateCov& pr = log[k + 1].p_prior;
    const StateCov& phi = log[k + 1].phi;
    // C = P_k|k Phi^T P_k+1|k^-1, computed as (P_k+1|k^-1 Phi P_k|k)^T.
    const StateCov c = (pr + reg).ldlt().solve(phi * pp).transpose();
    const ErrorState d = c * boxminus(xs[k + 1], log[k + 1].prior);
    xs[k] = boxplus(log[k].posterior, d);
  }
  // Per-sample: interpolate the correction across each step.
  std::size_t start = 0;
  for (std::size_t k = 0; k < k_n; ++k) {
    const std::size_t end = log[k].last_sample;
    const ErrorState d_end = boxminus(xs[k], log[k].prior);
    const ErrorState d_start = k == 0 ? d_end : boxminus(xs[k - 1], log[k - 1].posterior);
    const std::size_t first = k == 0 ? 0 : start;
    const double span = static_cast<double>(end + 1 - first);
    for (std::size_t j = first; j < end; ++j) {
      const double w = static_cast<double>(j + 1 - first) / span;
      out[j] = boxplus(fwd[j], (1.0 - w) * d_start + w * d_end);
    }
    out[end] = xs[k];
    out[end].t_ns = fwd[end].t_ns;
    start = end + 1;
  }
  return out;
}

}  // namespace

Trajectory4D run_positioning(const Recording& rec, const PositionerSettings& settings, bool smooth,
                             const ProgressFn& progress, const BeforeSampleFn& before_sample) {
  if (rec.imu.size() < 2) {
    throw InvalidArgument("recording '" + rec.source + "' has " + std::to_string(rec.imu.size()) +
                          " IMU samples; at least 2 are needed");
  }
  const double rate = rec.imu_rate_hz();
  Positioner4D pos(settings, rate, rec.noise);
  pos.keep_history(smooth);
  Trajectory4D traj;
  pos.reserve_output(rec.imu.size());
  std::size_t mi = 0;
  const std::size_t n = rec.imu.size();
  const std::size_t step = std::max<std::size_t>(1, n / 100);
  for (std::size_t i = 0; i < n; ++i) {
    const auto& s = rec.imu[i];
    while (mi < rec.mag.size() && rec.mag[mi].t_ns <= s.t_ns) pos.push_mag(rec.mag[mi++]);
    if (before_sample) before_sample(pos, s.t_ns);
    pos.push_imu(s);
    if (progress && i % step == 0) progress(static_cast<double>(i) / static_cast<double>(n));
  }
  pos.finish();
  pos.drain(traj.poses);
  traj.stats = pos.stats();
  if (smooth) {
    const auto states = smooth_states(pos.state_history(), pos.smoother_log());
    Pose4DBuilder builder(pos.settings());
    traj.poses.clear();
    for (std::size_t i = 0; i < states.size(); ++i) {
      traj.poses.push_back(builder.next(states[i], pos.flag_history()[i], pos.statistic_history()[i]));
    }
    traj.smoothed = true;
  }
  if (progress) progress(1.0);
  return traj;
}

}  // namespace nav4d::imu
