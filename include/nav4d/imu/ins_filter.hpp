/// @file
/// @brief Error-state Kalman filter for strapdown inertial navigation (15 states: position,
/// velocity, attitude error, gyro bias, accel bias) with zero-velocity, zero-rate and
/// magnetometer-heading updates. World frame ENU internally (z up); outputs convert frames.
///
/// Attitude error convention: R_true = Exp(dtheta) R_est, dtheta in the world frame (left
/// perturbation), documented in docs/conventions.md.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <optional>

#include "nav4d/imu/imu_types.hpp"

namespace nav4d::imu {

inline constexpr int kStateDim = 15;
using StateCov = Eigen::Matrix<double, kStateDim, kStateDim>;
using ErrorState = Eigen::Matrix<double, kStateDim, 1>;

/// Nominal navigation state, ENU world frame.
struct NavState {
  std::int64_t t_ns = 0;
  Eigen::Vector3d p = Eigen::Vector3d::Zero();            ///< position, m
  Eigen::Vector3d v = Eigen::Vector3d::Zero();            ///< velocity, m/s
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();  ///< body -> world
  Eigen::Vector3d bg = Eigen::Vector3d::Zero();           ///< gyro bias, rad/s
  Eigen::Vector3d ba = Eigen::Vector3d::Zero();           ///< accel bias, m/s^2
};

/// x (+) dx: applies an error state to a nominal state.
[[nodiscard]] NavState boxplus(const NavState& x, const ErrorState& dx);
/// a (-) b: the error state that takes b to a.
[[nodiscard]] ErrorState boxminus(const NavState& a, const NavState& b);

struct InsSettings {
  ImuNoise noise;
  double gravity = 9.80665;      ///< m/s^2
  double zupt_sigma_mps = 0.01;  ///< zero-velocity pseudo-measurement noise, m/s
  double zupt_gate_chi2 = 50.0;  ///< reject ZUPT innovations above this (3 dof)
  double zaru_scale = 1.0;       ///< zero-rate update noise = scale * per-sample gyro noise
  /// Heading noise per magnetometer update, rad. Large on purpose: indoor fields bend by degrees
  /// from place to place, so heading leans on the gyro and follows the magnetometer slowly.
  double mag_heading_sigma_rad = 3.0;
  /// The update interval mag_heading_sigma_rad refers to: an update standing for a span dt of
  /// magnetometer data gets the variance sigma^2 * mag_sigma_interval_s / dt, so the heading
  /// information per second does not depend on the IMU, magnetometer or update rates.
  double mag_sigma_interval_s = 0.02;
  double mag_gate_chi2 = 9.0;       ///< innovation gate of the heading update (1 dof)
  double mag_norm_tol = 0.10;       ///< reject |B| outside (1 +- tol) |B_ref|
  double mag_dip_tol_rad = 0.0873;  ///< reject dip angles farther than this from the reference
  /// Heading update Jacobian on all three attitude-error axes (evaluated at the reference field);
  /// false: yaw only.
  bool mag_full_jacobian = false;
  double init_sigma_position = 1e-3;  ///< m (a start at a known point; a GNSS start sets the fix's sigma)
  /// Earth's rotation in the world frame, rad/s (zero: a flat, non-rotating world). A run with a
  /// geodetic datum sets it (geo::LocalFrame::earth_rate_enu): the gyro's share of it is removed
  /// and the Coriolis acceleration -2 w x v applied.
  Eigen::Vector3d earth_rate_world = Eigen::Vector3d::Zero();
  double init_sigma_tilt_rad = 0.01;
  double init_sigma_yaw_rad = 0.2;
  double init_sigma_gyro_bias = 0.005;
  double init_sigma_accel_bias = 0.05;
  double init_sigma_velocity = 0.01;
  /// false: orientation only (AHRS mode); position and velocity stay zero.
  bool integrate_translation = true;
  double gravity_gate_chi2 = 16.0;  ///< innovation gate of the gravity update (3 dof)
  /// Unmodelled gyro errors (scale factor, misalignment) as attitude process noise proportional
  /// to the rotation rate: q = (gyro_scale_sigma |w|)^2 per second (relative, 0.01 = 1 %).
  double gyro_scale_sigma = 0.003;
  void validate() const;
};

/// Why a magnetometer sample did or did not update the heading.
enum class MagDecision { kNone, kUsed, kRejectedNorm, kRejectedDip, kRejectedInnovation };

/// Error-state Kalman filter. Propagation runs per IMU sample for the nominal state and per call
/// of propagate_covariance() for the covariance (block-averaged, see docs/equations.md#eq-5).
class InsFilter {
 public:
  explicit InsFilter(const InsSettings& settings);

  /// Starts the filter at a state; covariance from the settings' initial sigmas.
  void initialize(const NavState& x0);
  /// Sets the magnetic reference field (world frame, uT) used by heading updates.
  void set_mag_reference(const Eigen::Vector3d& b_world_ut);

  /// Strapdown step from the previous sample to `s` (midpoint integration). Accumulates what
  /// propagate_covariance() needs.
  void integrate(const ImuSample& s, double dt);
  /// Propagates the covariance over the samples integrated since the last call.
  void propagate_covariance();

  /// Zero-velocity update; returns false if the innovation gate rejected it. With `force` the
  /// gate is skipped (used after a long stationary stretch whose updates were all rejected).
  bool update_zero_velocity(bool force = false);
  /// After a gap in the IMU stream that was not integrated across: the velocity becomes unknown
  /// (zero with standard deviation `velocity_sigma_mps` per axis, uncorrelated with the rest) and
  /// the position's uncertainty grows by `position_sigma_m` per axis.
  void reset_velocity(double velocity_sigma_mps, double position_sigma_m);
  /// Zero angular-rate update at rest: `gyro_mean_raw` is the raw gyro averaged over
  /// `averaging_s` seconds, which then measures the gyro bias.
  void update_zero_rate(const Eigen::Vector3d& gyro_mean_raw, double averaging_s);
  /// Gravity (tilt) update from a raw accelerometer sample, assuming no linear acceleration
  /// beyond `sigma_lin_mps2` (AHRS mode). Returns false if the innovation gate rejected it.
  bool update_gravity(const Eigen::Vector3d& accel_raw, double sigma_lin_mps2);
  /// Gravity (tilt) update from the accelerometer low-passed in the world frame (time constant
  /// `tau_s`), so that linear accelerations average out (the idea of VQF's tilt correction).
  /// Uses the world-frame specific force integrated since the previous call; with use = false
  /// that span is discarded (rejected as linear acceleration).
  void update_gravity_lowpass(double tau_s, double sigma_mps2, bool use = true);
  /// Mean world-frame specific force since the last gravity update (m/s^2), or zero.
  [[nodiscard]] Eigen::Vector3d gravity_span_mean() const;
  /// Heading update from a magnetometer sample (body frame, uT) taken at the current attitude,
  /// or, given `q_at_sample`, at that attitude (a sample a few IMU steps old: its innovation is
  /// formed with the attitude of its own time, the correction applies to the current state).
  /// `span_s` is the span of magnetometer data the update stands for (0: mag_sigma_interval_s).
  MagDecision update_mag_heading(const Eigen::Vector3d& m_body_ut, const Eigen::Quaterniond* q_at_sample = nullptr,
                                 double span_s = 0.0);

  /// A general measurement update (the aiding references: visual fixed points, GNSS): innovation
  /// y = z - h(x) (m), Jacobian H (m x 15) of h with respect to the error state, noise R (m x m).
  /// Joseph form. With gate_chi2 > 0 the update is skipped when y^T S^-1 y exceeds it; returns
  /// whether it was applied. Throws InvalidArgument on mismatched sizes or non-finite values.
  bool update(const Eigen::VectorXd& y, const Eigen::MatrixXd& h, const Eigen::MatrixXd& r, double gate_chi2 = 0.0);
  /// The same update in information form, for many measurements with block-diagonal noise:
  /// given M = H^T R^-1 H and b = H^T R^-1 y (15 x 15 and 15, summed over the blocks), the
  /// posterior is P+ = (I + P M)^-1 P and dx = P+ b: a 15 x 15 solve whatever the number of rows
  /// (the Kalman form factors an m x m matrix). Returns false if I + P M is singular.
  bool update_information(const StateCov& m, const ErrorState& b);
  /// Replaces the covariance (symmetrised; must be finite): re-anchoring a reference frame or
  /// declaring a state unknown.
  void set_covariance(const StateCov& p);

  [[nodiscard]] const NavState& state() const { return x_; }
  [[nodiscard]] const StateCov& covariance() const { return p_; }
  /// Transition matrix of the last propagate_covariance() call.
  [[nodiscard]] StateCov last_transition() const;
  [[nodiscard]] const InsSettings& settings() const { return s_; }
  [[nodiscard]] bool has_mag_reference() const { return mag_ref_.has_value(); }

 private:
  void apply_correction(const ErrorState& dx);
  /// update() in storage of at most MaxRows rows (Eigen::Dynamic: any).
  template <int MaxRows>
  bool update_small(const Eigen::VectorXd& y, const Eigen::MatrixXd& h, const Eigen::MatrixXd& r, double gate_chi2);
  /// Update with a direct measurement of the three states at `index` (innovation y, noise
  /// variance r_var per axis); with `gate` the chi-square gate zupt_gate_chi2 applies.
  bool update_direct3(int index, const Eigen::Vector3d& y, double r_var, bool gate);
  InsSettings s_;
  NavState x_;
  Eigen::Matrix3d r_cur_ = Eigen::Matrix3d::Identity();  // x_.q as a matrix, if r_valid_
  bool r_valid_ = false;
  StateCov p_ = StateCov::Identity();
  // Blocks of the last transition matrix (see last_transition()).
  double phi_t_ = 0.0;
  Eigen::Matrix3d phi_d_ = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d phi_e_ = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d phi_f_ = Eigen::Matrix3d::Zero();
  Eigen::Vector3d g_world_;
  bool earth_rotates_ = false;
  // Accumulators over the current covariance block.
  double acc_dt_ = 0.0;
  Eigen::Vector3d acc_f_world_ = Eigen::Vector3d::Zero();  // sum of R f dt
  Eigen::Matrix3d acc_r_ = Eigen::Matrix3d::Zero();        // sum of R dt
  double acc_w2_ = 0.0;                                    // sum of |w|^2 dt
  Eigen::Vector3d last_gyro_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d last_accel_ = Eigen::Vector3d::Zero();
  bool have_last_ = false;
  std::optional<Eigen::Vector3d> mag_ref_;
  Eigen::Vector3d acc_lp_world_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d grav_f_sum_ = Eigen::Vector3d::Zero();
  double grav_dt_ = 0.0;
  bool acc_lp_init_ = false;
  double mag_ref_norm_ = 0.0;
  double mag_ref_dip_ = 0.0;
  double mag_ref_heading_ = 0.0;
};

}  // namespace nav4d::imu
