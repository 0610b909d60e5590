/// @file
/// @brief Sensor-based 4D positioning pipeline (paper Section "Design of Sensor based
/// 4D-Navigation"; docs/equations.md).
#include "nav4d/imu/positioner4d.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <deque>
#include <iterator>
#include <limits>
#include <sstream>
#include <utility>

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

void Positioner4D::drain_history(SmootherHistory& out) {
  out.states = std::move(states_);
  out.flags = std::move(flags_);
  out.statistics = std::move(stats_hist_);
  out.log = std::move(log_);
  states_.clear();
  flags_.clear();
  stats_hist_.clear();
  log_.clear();
}

// ---------------------------------------------------------------------------------------------
WindowedSmoother::WindowedSmoother(const PositionerSettings& settings, std::size_t window_steps,
                                   std::size_t overlap_steps)
    : builder_(settings), window_(window_steps), overlap_(overlap_steps) {
  if (window_ < 1) throw InvalidArgument("the smoothing window must hold at least 1 step");
}

void WindowedSmoother::add(SmootherHistory&& h, std::vector<Pose4D>& out) {
  const bool windowed = window_ != std::numeric_limits<std::size_t>::max();
  if (windowed && buf_.log.capacity() < window_ + overlap_) {
    // The log's room once, for a window and its overlap (and a chunk's steps beyond them).
    buf_.log.reserve(window_ + overlap_ + std::max<std::size_t>(h.log.size(), 2048));
  }
  if (buf_.states.empty() && buf_.log.empty() && !windowed) {
    const std::size_t base = base_sample_;
    buf_ = std::move(h);
    base_sample_ = base;
  } else {
    buf_.states.insert(buf_.states.end(), h.states.begin(), h.states.end());
    buf_.flags.insert(buf_.flags.end(), h.flags.begin(), h.flags.end());
    buf_.statistics.insert(buf_.statistics.end(), h.statistics.begin(), h.statistics.end());
    buf_.log.insert(buf_.log.end(), std::make_move_iterator(h.log.begin()), std::make_move_iterator(h.log.end()));
  }
  while (windowed && buf_.log.size() >= window_ + overlap_) {
    smooth_window(false, out);
  }
}

void WindowedSmoother::finish(std::vector<Pose4D>& out) { smooth_window(true, out); }

/// The backward pass over the buffered steps (from the newest, whose smoothed state is its
/// filtered one), then the per-sample states: each step's correction interpolated across its
/// samples. Final: everything; otherwise the oldest window_ steps and their samples.
void WindowedSmoother::smooth_window(bool final, std::vector<Pose4D>& out) {
  const auto& log = buf_.log;
  const std::size_t k_n = log.size();
  const std::size_t emit = final ? k_n : std::min(window_, k_n);
  std::vector<NavState> xs(k_n);
  if (k_n > 0) xs[k_n - 1] = log[k_n - 1].posterior;
  const StateCov reg = StateCov::Identity() * 1e-15;
  for (std::size_t k = k_n; k-- > 1;) {
    const StateCov& pp = log[k - 1].p_posterior;
    const StateCov& pr = log[k].p_prior;
    const StateCov& phi = log[k].phi;
    // C = P_k|k Phi^T P_k+1|k^-1, computed as (P_k+1|k^-1 Phi P_k|k)^T.
    const StateCov c = (pr + reg).ldlt().solve(phi * pp).transpose();
    const ErrorState d = c * boxminus(xs[k], log[k].prior);
    xs[k - 1] = boxplus(log[k - 1].posterior, d);
  }
  // A history of one step is the filter's own (as a one-pass smoother leaves it).
  const bool pass_through = !prev_ && k_n < 2 && final;
  std::size_t next = base_sample_;  // global index of the next sample to give out
  const auto emit_state = [&](const NavState& x, std::size_t global) {
    const std::size_t j = global - base_sample_;
    out.push_back(builder_.next(x, buf_.flags[j], buf_.statistics[j]));
  };
  if (!pass_through) {
    for (std::size_t k = 0; k < emit; ++k) {
      const std::size_t end = log[k].last_sample;
      const ErrorState d_end = boxminus(xs[k], log[k].prior);
      ErrorState d_start = d_end;
      if (k > 0) {
        d_start = boxminus(xs[k - 1], log[k - 1].posterior);
      } else if (prev_) {
        d_start = boxminus(prev_->smoothed, prev_->posterior);
      }
      const std::size_t first = next;
      const double span = static_cast<double>(end + 1 - first);
      for (std::size_t g = first; g < end; ++g) {
        const double w = static_cast<double>(g + 1 - first) / span;
        emit_state(boxplus(buf_.states[g - base_sample_], (1.0 - w) * d_start + w * d_end), g);
      }
      NavState x_end = xs[k];
      x_end.t_ns = buf_.states[end - base_sample_].t_ns;
      emit_state(x_end, end);
      next = end + 1;
    }
  }
  if (final) {
    // Samples after the last step keep their forward states.
    for (std::size_t g = next; g < base_sample_ + buf_.states.size(); ++g) emit_state(buf_.states[g - base_sample_], g);
    base_sample_ += buf_.states.size();
    buf_ = SmootherHistory{};
    ++windows_;
    return;
  }
  prev_ = Previous{log[emit - 1].posterior, xs[emit - 1]};
  const std::size_t drop = next - base_sample_;
  buf_.states.erase(buf_.states.begin(), buf_.states.begin() + static_cast<std::ptrdiff_t>(drop));
  buf_.flags.erase(buf_.flags.begin(), buf_.flags.begin() + static_cast<std::ptrdiff_t>(drop));
  buf_.statistics.erase(buf_.statistics.begin(), buf_.statistics.begin() + static_cast<std::ptrdiff_t>(drop));
  buf_.log.erase(buf_.log.begin(), buf_.log.begin() + static_cast<std::ptrdiff_t>(emit));
  base_sample_ = next;
  ++windows_;
}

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
    WindowedSmoother smoother(pos.settings(), std::numeric_limits<std::size_t>::max(), 0);
    SmootherHistory history;
    pos.drain_history(history);
    const std::size_t n_poses = traj.poses.size();
    traj.poses.clear();
    reserve_large(traj.poses, n_poses);
    smoother.add(std::move(history), traj.poses);
    smoother.finish(traj.poses);
    traj.smoothed = true;
  }
  if (progress) progress(1.0);
  return traj;
}

StreamRun run_positioning(RecordingSource& source, const PositionerSettings& settings, bool smooth,
                          const StreamSinks& sinks, const ProgressFn& progress, const StreamSmoothing& smoothing) {
  Recording chunk;
  StreamRun run;
  std::optional<Positioner4D> pos;
  std::optional<WindowedSmoother> smoother;
  std::deque<MagSample> mags;  // magnetometer samples after the chunk's last IMU sample wait for the next
  std::vector<Pose4D> poses;
  SmootherHistory history;
  const auto hand_on = [&] {
    if (poses.empty()) return;
    run.poses += poses.size();
    if (sinks.poses) sinks.poses(poses);
    poses.clear();
  };
  // The poses (and the smoother's history) are handed on every kFlushEvery samples, whatever the
  // chunk's size: what is held between hand-offs stays small.
  constexpr std::size_t kFlushEvery = 4096;
  const auto flush = [&] {
    pos->drain(poses);
    if (smooth) {
      poses.clear();
      pos->drain_history(history);
      smoother->add(std::move(history), poses);
    }
    hand_on();
  };
  while (source.next(chunk)) {
    if (!pos) {
      double rate = chunk.imu_rate_hz();
      if (!(rate > 0) && chunk.imu.size() < 2) {
        // A first chunk of one sample: the rate needs the next.
        Recording more;
        if (source.next(more)) {
          chunk.imu.insert(chunk.imu.end(), more.imu.begin(), more.imu.end());
          chunk.mag.insert(chunk.mag.end(), more.mag.begin(), more.mag.end());
          chunk.truth.insert(chunk.truth.end(), more.truth.begin(), more.truth.end());
        }
        rate = chunk.imu_rate_hz();
      }
      if (chunk.imu.size() < 2) break;
      pos.emplace(settings, rate, source.info().noise);
      pos->keep_history(smooth);
      if (smooth) smoother.emplace(pos->settings(), smoothing.window_steps, smoothing.overlap_steps);
    }
    run.imu_samples += chunk.imu.size();
    run.mag_samples += chunk.mag.size();
    run.truth_samples += chunk.truth.size();
    if (sinks.chunk) sinks.chunk(chunk);
    mags.insert(mags.end(), chunk.mag.begin(), chunk.mag.end());
    std::size_t since_flush = 0;
    for (const auto& s : chunk.imu) {
      while (!mags.empty() && mags.front().t_ns <= s.t_ns) {
        pos->push_mag(mags.front());
        mags.pop_front();
      }
      pos->push_imu(s);
      if (++since_flush == kFlushEvery) {
        flush();
        since_flush = 0;
      }
    }
    flush();
    if (progress) progress(source.progress());
  }
  if (!pos || run.imu_samples < 2) {
    throw InvalidArgument("recording '" + source.info().source + "' has " + std::to_string(run.imu_samples) +
                          " IMU samples; at least 2 are needed");
  }
  pos->finish();
  pos->drain(poses);
  if (smooth) {
    poses.clear();
    pos->drain_history(history);
    smoother->add(std::move(history), poses);
    smoother->finish(poses);
    run.smoothed = true;
    run.smoothing_windows = smoother->windows();
  }
  hand_on();
  run.stats = pos->stats();
  if (progress) progress(1.0);
  return run;
}

}  // namespace nav4d::imu
