/// @file
/// @brief Error-state Kalman filter (see docs/equations.md#eq-5 and #eq-6).
#include "nav4d/imu/ins_filter.hpp"
#include "nav4d/spacetime/so3.hpp"

#include <Eigen/Dense>
#include <array>
#include <cmath>
#include <type_traits>

#include "nav4d/core/check.hpp"
#include "nav4d/core/error.hpp"
#include "nav4d/core/format.hpp"

namespace nav4d::imu {

using spacetime::exp_so3;
using spacetime::log_so3;
using spacetime::skew;
namespace {
constexpr int kP = 0;
constexpr int kV = 3;
constexpr int kT = 6;  // attitude error
constexpr int kBg = 9;
constexpr int kBa = 12;

double wrap_pi(double a) {
  while (a > M_PI) a -= 2 * M_PI;
  while (a <= -M_PI) a += 2 * M_PI;
  return a;
}

double heading_of(const Eigen::Vector3d& u) { return std::atan2(u.y(), u.x()); }
}  // namespace

NavState boxplus(const NavState& x, const ErrorState& dx) {
  NavState y = x;
  y.p += dx.segment<3>(kP);
  y.v += dx.segment<3>(kV);
  y.q = (exp_so3(dx.segment<3>(kT)) * x.q).normalized();
  y.bg += dx.segment<3>(kBg);
  y.ba += dx.segment<3>(kBa);
  return y;
}

ErrorState boxminus(const NavState& a, const NavState& b) {
  ErrorState d;
  d.segment<3>(kP) = a.p - b.p;
  d.segment<3>(kV) = a.v - b.v;
  d.segment<3>(kT) = log_so3(a.q * b.q.conjugate());
  d.segment<3>(kBg) = a.bg - b.bg;
  d.segment<3>(kBa) = a.ba - b.ba;
  return d;
}

void InsSettings::validate() const {
  noise.validate();
  require_positive("gravity", gravity);
  require_positive("zupt_sigma_mps", zupt_sigma_mps);
  require_positive("zupt_gate_chi2", zupt_gate_chi2);
  require_positive("zaru_scale", zaru_scale);
  require_positive("mag_heading_sigma_rad", mag_heading_sigma_rad);
  require_positive("mag_gate_chi2", mag_gate_chi2);
  require_positive("mag_sigma_interval_s", mag_sigma_interval_s);
  require_positive("mag_norm_tol", mag_norm_tol);
  require_positive("mag_dip_tol_rad", mag_dip_tol_rad);
  require_positive("init_sigma_position", init_sigma_position);
  if (!earth_rate_world.allFinite() || earth_rate_world.norm() > 1e-3) {
    throw InvalidArgument("earth_rate_world must be finite and below 1e-3 rad/s (Earth: 7.29e-5)");
  }
  require_positive("init_sigma_tilt_rad", init_sigma_tilt_rad);
  require_positive("init_sigma_yaw_rad", init_sigma_yaw_rad);
  require_positive("init_sigma_gyro_bias", init_sigma_gyro_bias);
  require_positive("init_sigma_accel_bias", init_sigma_accel_bias);
  require_positive("init_sigma_velocity", init_sigma_velocity);
  require_positive("gravity_gate_chi2", gravity_gate_chi2);
  require_non_negative("gyro_scale_sigma", gyro_scale_sigma);
}

InsFilter::InsFilter(const InsSettings& settings) : s_(settings) {
  s_.validate();
  g_world_ = Eigen::Vector3d(0, 0, -s_.gravity);
  earth_rotates_ = !s_.earth_rate_world.isZero(0.0);
}

void InsFilter::initialize(const NavState& x0) {
  const double qn = x0.q.norm();
  if (!(qn > 0.0) || !std::isfinite(qn)) {
    throw InvalidArgument("initial attitude quaternion has norm " + fmt_num(qn) + "; a unit quaternion is expected");
  }
  x_ = x0;
  x_.q.coeffs() /= qn;
  r_valid_ = false;
  p_.setZero();
  const double v2 = s_.init_sigma_velocity * s_.init_sigma_velocity;
  p_.block<3, 3>(kP, kP).diagonal().setConstant(s_.init_sigma_position * s_.init_sigma_position);
  p_.block<3, 3>(kV, kV).diagonal().setConstant(v2);
  p_(kT, kT) = p_(kT + 1, kT + 1) = s_.init_sigma_tilt_rad * s_.init_sigma_tilt_rad;
  p_(kT + 2, kT + 2) = s_.init_sigma_yaw_rad * s_.init_sigma_yaw_rad;
  p_.block<3, 3>(kBg, kBg).diagonal().setConstant(s_.init_sigma_gyro_bias * s_.init_sigma_gyro_bias);
  p_.block<3, 3>(kBa, kBa).diagonal().setConstant(s_.init_sigma_accel_bias * s_.init_sigma_accel_bias);
  if (!s_.integrate_translation) {
    // Orientation only: no position/velocity states, and without them the accelerometer bias
    // cannot be told apart from tilt, so it stays at its alignment value.
    p_.topLeftCorner<6, 6>().setZero();
    p_.block<3, 3>(kBa, kBa).setZero();
    x_.p.setZero();
    x_.v.setZero();
  }
  have_last_ = false;
  acc_dt_ = 0.0;
  acc_f_world_.setZero();
  acc_r_.setZero();
  acc_w2_ = 0.0;
}

void InsFilter::set_mag_reference(const Eigen::Vector3d& b_world_ut) {
  require_finite("magnetic reference field", b_world_ut);
  mag_ref_ = b_world_ut;
  mag_ref_norm_ = b_world_ut.norm();
  require_positive("|magnetic reference field|", mag_ref_norm_);
  mag_ref_dip_ = std::asin(-b_world_ut.z() / mag_ref_norm_);
  mag_ref_heading_ = heading_of(b_world_ut);
}

void InsFilter::integrate(const ImuSample& s, double dt) {
  if (!have_last_) {
    last_gyro_ = s.gyro_radps;
    last_accel_ = s.accel_mps2;
    have_last_ = true;
  }
  // The attitude's matrix is kept from the previous step unless a correction changed it.
  if (!r_valid_) r_cur_ = x_.q.toRotationMatrix();
  const Eigen::Matrix3d r0 = r_cur_;
  Eigen::Vector3d w = 0.5 * (last_gyro_ + s.gyro_radps) - x_.bg;
  if (earth_rotates_) w -= r0.transpose() * s_.earth_rate_world;
  Eigen::Quaterniond q1 = x_.q * exp_so3(w * dt);
  // Both factors are unit, so |q1|^2 = 1 + e with e of a few ulp: one Newton step for
  // 1/sqrt(1 + e), (3 - |q1|^2) / 2, renormalises to rounding without a square root or division.
  q1.coeffs() *= 0.5 * (3.0 - q1.squaredNorm());
  const Eigen::Matrix3d r1 = q1.toRotationMatrix();
  const Eigen::Vector3d f0 = r0 * (last_accel_ - x_.ba);
  const Eigen::Vector3d f1 = r1 * (s.accel_mps2 - x_.ba);
  const Eigen::Vector3d f_mid = 0.5 * (f0 + f1);
  if (s_.integrate_translation) {
    Eigen::Vector3d a = f_mid + g_world_;
    if (earth_rotates_) a -= 2.0 * s_.earth_rate_world.cross(x_.v);
    x_.p += x_.v * dt + 0.5 * a * dt * dt;
    x_.v += a * dt;
  }
  x_.q = q1;
  r_cur_ = r1;
  r_valid_ = true;
  x_.t_ns = s.t_ns;
  acc_dt_ += dt;
  acc_f_world_ += f_mid * dt;
  grav_f_sum_ += f_mid * dt;
  grav_dt_ += dt;
  acc_r_ += 0.5 * (r0 + r1) * dt;
  acc_w2_ += w.squaredNorm() * dt;
  last_gyro_ = s.gyro_radps;
  last_accel_ = s.accel_mps2;
}

void InsFilter::propagate_covariance() {
  const double t = acc_dt_;
  phi_t_ = t > 0.0 ? t : 0.0;
  if (!(t > 0.0)) return;
  const Eigen::Vector3d f = acc_f_world_ / t;
  const Eigen::Matrix3d r = acc_r_ / t;
  const Eigen::Matrix3d fx = skew(f);
  const bool tr = s_.integrate_translation;
  // Phi = I + N (docs/equations.md#eq-5): N has the blocks N_pv = t I, N_pθ = (t/2) D,
  // N_pbg = (t/3) E, N_pba = (t/2) F, N_vθ = D, N_vbg = E, N_vba = F, N_θbg = F with
  // D = -[f]x t, E = [f]x R t^2/2, F = -R t (A is nilpotent: the series ends after A^3).
  phi_d_ = tr ? Eigen::Matrix3d(-fx * t) : Eigen::Matrix3d::Zero();
  phi_e_ = tr ? Eigen::Matrix3d(fx * r * (t * t / 2)) : Eigen::Matrix3d::Zero();
  phi_f_ = -r * t;
  const Eigen::Matrix3d& d = phi_d_;
  const Eigen::Matrix3d& e = phi_e_;
  const Eigen::Matrix3d& fm = phi_f_;
  // P' = Phi P Phi^T + Q on 3x3 blocks (indices 0 p, 1 v, 2 θ, 3 bg, 4 ba), upper triangle
  // only, then mirrored: M = Phi P (blocks M_ik, k >= i), P'_ij = sum_k M_ik Phi_jk^T (k >= j).
  const auto pb = [&](int i, int k) { return p_.block<3, 3>(3 * i, 3 * k); };
  std::array<std::array<Eigen::Matrix3d, 5>, 3> m;
  for (int k = 0; k < 5; ++k) {
    // Rows p and v share the products with D, E, F.
    const Eigen::Matrix3d pf = fm * pb(4, k);
    if (tr) {
      const Eigen::Matrix3d y = d * pb(2, k);
      const Eigen::Matrix3d z = e * pb(3, k);
      m[0][static_cast<std::size_t>(k)] = pb(0, k) + t * pb(1, k) + (t / 2) * y + (t / 3) * z + (t / 2) * pf;
      if (k >= 1) m[1][static_cast<std::size_t>(k)] = pb(1, k) + y + z + pf;
    } else {
      // Orientation only: the rows p and v of Phi are those of the identity.
      m[0][static_cast<std::size_t>(k)] = pb(0, k);
      m[1][static_cast<std::size_t>(k)] = pb(1, k);
    }
    if (k >= 2) m[2][static_cast<std::size_t>(k)] = pb(2, k) + fm * pb(3, k);
  }
  const auto mb = [&](int i, int k) -> const Eigen::Matrix3d& {
    return m[static_cast<std::size_t>(i)][static_cast<std::size_t>(k)];
  };
  const auto set = [&]<int I, int J>(std::integral_constant<int, I>, std::integral_constant<int, J>,
                                     const Eigen::Matrix3d& v) {
    // Element by element: a 3x3 block of the 15x15 matrix is unaligned, and Eigen's block
    // assignment ends up as an out-of-line loop per block.
    for (int col = 0; col < 3; ++col) {
      for (int row = 0; row < 3; ++row) {
        p_(3 * I + row, 3 * J + col) = v(row, col);
        if constexpr (I != J) p_(3 * J + col, 3 * I + row) = v(row, col);
      }
    }
  };
  constexpr std::integral_constant<int, 0> s0;
  constexpr std::integral_constant<int, 1> s1;
  constexpr std::integral_constant<int, 2> s2;
  constexpr std::integral_constant<int, 3> s3;
  constexpr std::integral_constant<int, 4> s4;
  const Eigen::Matrix3d dt_ = d.transpose();
  const Eigen::Matrix3d et = e.transpose();
  const Eigen::Matrix3d ft = fm.transpose();
  if (tr) {
    const Eigen::Matrix3d a0 = mb(0, 2) * dt_;
    const Eigen::Matrix3d b0 = mb(0, 3) * et;
    const Eigen::Matrix3d c0 = mb(0, 4) * ft;
    const Eigen::Matrix3d p00 = mb(0, 0) + t * mb(0, 1) + (t / 2) * a0 + (t / 3) * b0 + (t / 2) * c0;
    const Eigen::Matrix3d p01 = mb(0, 1) + a0 + b0 + c0;
    const Eigen::Matrix3d p11 = mb(1, 1) + mb(1, 2) * dt_ + mb(1, 3) * et + mb(1, 4) * ft;
    set(s0, s0, 0.5 * (p00 + p00.transpose()));
    set(s0, s1, p01);
    set(s1, s1, 0.5 * (p11 + p11.transpose()));
  }
  set(s0, s2, mb(0, 2) + mb(0, 3) * ft);
  set(s0, s3, mb(0, 3));
  set(s0, s4, mb(0, 4));
  set(s1, s2, mb(1, 2) + mb(1, 3) * ft);
  set(s1, s3, mb(1, 3));
  set(s1, s4, mb(1, 4));
  const Eigen::Matrix3d p22 = mb(2, 2) + mb(2, 3) * ft;
  set(s2, s2, 0.5 * (p22 + p22.transpose()));
  set(s2, s3, mb(2, 3));
  set(s2, s4, mb(2, 4));

  const double qa = s_.noise.accel_noise_density * s_.noise.accel_noise_density;
  const double qg = s_.noise.gyro_noise_density * s_.noise.gyro_noise_density;
  const double qbg = s_.noise.gyro_random_walk * s_.noise.gyro_random_walk;
  const double qba = s_.noise.accel_random_walk * s_.noise.accel_random_walk;
  const double qs = s_.gyro_scale_sigma * s_.gyro_scale_sigma * acc_w2_;  // integral of (s|w|)^2
  if (tr) {
    p_.block<3, 3>(kP, kP).diagonal().array() += qa * t * t * t / 3;
    p_.block<3, 3>(kP, kV).diagonal().array() += qa * t * t / 2;
    p_.block<3, 3>(kV, kP).diagonal().array() += qa * t * t / 2;
    p_.block<3, 3>(kV, kV).diagonal().array() += qa * t;
    p_.block<3, 3>(kBa, kBa).diagonal().array() += qba * t;
  }
  p_.block<3, 3>(kT, kT).diagonal().array() += qg * t + qs;
  p_.block<3, 3>(kBg, kBg).diagonal().array() += qbg * t;
  acc_dt_ = 0.0;
  acc_f_world_.setZero();
  acc_r_.setZero();
  acc_w2_ = 0.0;
}

StateCov InsFilter::last_transition() const {
  StateCov phi = StateCov::Identity();
  const double t = phi_t_;
  if (!(t > 0.0)) return phi;
  if (s_.integrate_translation) {
    phi.block<3, 3>(kP, kV) = Eigen::Matrix3d::Identity() * t;
    phi.block<3, 3>(kP, kT) = (t / 2) * phi_d_;
    phi.block<3, 3>(kP, kBg) = (t / 3) * phi_e_;
    phi.block<3, 3>(kP, kBa) = (t / 2) * phi_f_;
    phi.block<3, 3>(kV, kT) = phi_d_;
    phi.block<3, 3>(kV, kBg) = phi_e_;
    phi.block<3, 3>(kV, kBa) = phi_f_;
  }
  phi.block<3, 3>(kT, kBg) = phi_f_;
  return phi;
}

void InsFilter::apply_correction(const ErrorState& dx) {
  x_ = boxplus(x_, dx);
  r_valid_ = false;
  // The low-passed world-frame accelerometer was rotated with the old attitude: rotate it along.
  if (acc_lp_init_) acc_lp_world_ = exp_so3(dx.segment<3>(kT)) * acc_lp_world_;
  if (!s_.integrate_translation) {
    x_.p.setZero();
    x_.v.setZero();
  }
}

bool InsFilter::update_direct3(int index, const Eigen::Vector3d& y, double r_var, bool gate) {
  // H selects the three states at `index`: S = P_bb + r I, K = P_:b S^-1, P -= K P_b:.
  // Fixed-size coefficient products (Eigen would take its general matrix product path for
  // 15x3x15 and pack both operands every time).
  const Eigen::Matrix<double, kStateDim, 3> pcol = p_.middleCols<3>(index);
  const Eigen::Matrix3d s_inv = (pcol.middleRows<3>(index) + Eigen::Matrix3d::Identity() * r_var).inverse();
  if (gate && y.dot(s_inv * y) > s_.zupt_gate_chi2) return false;
  const Eigen::Matrix<double, kStateDim, 3> k = pcol.lazyProduct(s_inv);
  apply_correction(k * y);
  p_.noalias() -= k.lazyProduct(pcol.transpose());
  p_ = 0.5 * (p_ + p_.transpose()).eval();
  return true;
}

bool InsFilter::update(const Eigen::VectorXd& y, const Eigen::MatrixXd& h, const Eigen::MatrixXd& r, double gate_chi2) {
  const Eigen::Index m = y.size();
  if (m == 0) return false;
  if (h.rows() != m || h.cols() != kStateDim || r.rows() != m || r.cols() != m) {
    throw InvalidArgument("measurement update: y has " + std::to_string(m) + " rows, H is " + std::to_string(h.rows()) +
                          "x" + std::to_string(h.cols()) + ", R is " + std::to_string(r.rows()) + "x" +
                          std::to_string(r.cols()) + "; expected H " + std::to_string(m) + "x" +
                          std::to_string(kStateDim) + " and R square of the same rows");
  }
  if (!y.allFinite() || !h.allFinite() || !r.allFinite()) {
    throw InvalidArgument("measurement update: non-finite innovation, Jacobian or noise");
  }
  // Small updates (every aiding reference's: up to 6 rows) in storage of fixed maximum size:
  // no heap allocation and Eigen's small-matrix products instead of its blocked GEMM.
  if (m <= 6) return update_small<6>(y, h, r, gate_chi2);
  return update_small<Eigen::Dynamic>(y, h, r, gate_chi2);
}

template <int MaxRows>
bool InsFilter::update_small(const Eigen::VectorXd& y, const Eigen::MatrixXd& h_in, const Eigen::MatrixXd& r_in,
                             double gate_chi2) {
  using HMat = Eigen::Matrix<double, Eigen::Dynamic, kStateDim, 0, MaxRows, kStateDim>;
  using PhtMat = Eigen::Matrix<double, kStateDim, Eigen::Dynamic, 0, kStateDim, MaxRows>;
  using SMat = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, MaxRows, MaxRows>;
  using YVec = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, MaxRows, 1>;
  const HMat h = h_in;
  const YVec yv = y;
  const PhtMat pht = p_ * h.transpose();
  const SMat s = h * pht + r_in;
  const Eigen::LDLT<SMat> ldlt(s);
  if (ldlt.info() != Eigen::Success || !ldlt.isPositive()) return false;
  if (gate_chi2 > 0.0 && yv.dot(ldlt.solve(yv)) > gate_chi2) return false;
  const PhtMat k = ldlt.solve(pht.transpose()).transpose();  // 15 x m
  apply_correction(k * yv);
  // Joseph form, expanded so that every product is 15 x m x 15 rather than 15 x 15 x 15:
  // (I - K H) P (I - K H)^T + K R K^T = P - K (P H^T)^T - (P H^T) K^T + K S K^T.
  const PhtMat ks = k * s;
  p_.noalias() -= k * pht.transpose();
  p_.noalias() -= pht * k.transpose();
  p_.noalias() += ks * k.transpose();
  p_ = 0.5 * (p_ + p_.transpose()).eval();
  return true;
}

bool InsFilter::update_information(const StateCov& m, const ErrorState& b) {
  if (!m.allFinite() || !b.allFinite()) throw InvalidArgument("information update: non-finite information");
  const StateCov a = StateCov::Identity() + p_ * m;
  const Eigen::PartialPivLU<StateCov> lu(a);
  if (!(std::abs(lu.determinant()) > 1e-300)) return false;
  StateCov p_new = lu.solve(p_);
  p_new = 0.5 * (p_new + p_new.transpose()).eval();
  const ErrorState dx = p_new * b;
  if (!dx.allFinite() || !p_new.allFinite()) return false;
  apply_correction(dx);
  p_ = p_new;
  return true;
}

void InsFilter::set_covariance(const StateCov& p) {
  if (!p.allFinite()) throw InvalidArgument("set_covariance: non-finite covariance");
  p_ = 0.5 * (p + p.transpose());
}

void InsFilter::reset_velocity(double velocity_sigma_mps, double position_sigma_m) {
  if (!s_.integrate_translation) return;
  x_.v.setZero();
  p_.block<3, kStateDim>(kV, 0).setZero();
  p_.block<kStateDim, 3>(0, kV).setZero();
  p_.block<3, 3>(kV, kV) = Eigen::Matrix3d::Identity() * velocity_sigma_mps * velocity_sigma_mps;
  p_.block<3, 3>(kP, kP) += Eigen::Matrix3d::Identity() * position_sigma_m * position_sigma_m;
}

bool InsFilter::update_zero_velocity(bool force) {
  if (!s_.integrate_translation) return true;
  return update_direct3(kV, -x_.v, s_.zupt_sigma_mps * s_.zupt_sigma_mps, !force);
}

void InsFilter::update_zero_rate(const Eigen::Vector3d& gyro_mean_raw, double averaging_s) {
  require_positive("zero-rate averaging time", averaging_s);
  const double sig = s_.zaru_scale * s_.noise.gyro_noise_density;
  update_direct3(kBg, gyro_mean_raw - x_.bg, sig * sig / averaging_s, false);
}

bool InsFilter::update_gravity(const Eigen::Vector3d& accel_raw, double sigma_lin_mps2) {
  require_positive("gravity update sigma", sigma_lin_mps2);
  const Eigen::Matrix3d rt = x_.q.toRotationMatrix().transpose();
  const Eigen::Vector3d h = rt * (-g_world_) + x_.ba;
  const Eigen::Vector3d y = accel_raw - h;
  Eigen::Matrix<double, 3, kStateDim> hm = Eigen::Matrix<double, 3, kStateDim>::Zero();
  hm.block<3, 3>(0, kT) = -rt * skew(g_world_);
  hm.block<3, 3>(0, kBa) = Eigen::Matrix3d::Identity();
  const Eigen::Matrix<double, kStateDim, 3> pht = p_ * hm.transpose();
  const Eigen::Matrix3d s = hm * pht + Eigen::Matrix3d::Identity() * (sigma_lin_mps2 * sigma_lin_mps2);
  const Eigen::LLT<Eigen::Matrix3d> llt(s);
  if (y.dot(llt.solve(y)) > s_.gravity_gate_chi2) return false;
  const Eigen::Matrix<double, kStateDim, 3> k = llt.solve(pht.transpose()).transpose();
  apply_correction(k * y);
  p_ -= k * pht.transpose();
  p_ = 0.5 * (p_ + p_.transpose()).eval();
  return true;
}

Eigen::Vector3d InsFilter::gravity_span_mean() const {
  return grav_dt_ > 0 ? Eigen::Vector3d(grav_f_sum_ / grav_dt_) : Eigen::Vector3d::Zero();
}

void InsFilter::update_gravity_lowpass(double tau_s, double sigma_mps2, bool use) {
  require_positive("gravity low-pass tau", tau_s);
  require_positive("gravity low-pass sigma", sigma_mps2);
  const double dt = grav_dt_;
  const Eigen::Vector3d f_world = gravity_span_mean();
  grav_f_sum_.setZero();
  grav_dt_ = 0.0;
  if (!use || !(dt > 0)) return;
  if (!acc_lp_init_) {
    acc_lp_world_ = f_world;
    acc_lp_init_ = true;
  } else {
    const double k = 1.0 - std::exp(-dt / tau_s);
    acc_lp_world_ += k * (f_world - acc_lp_world_);
  }
  // Model: acc_lp = Exp(-dtheta) (0, 0, g)  =>  y = acc_lp - up*g = [up g]x dtheta (x, y rows).
  const Eigen::Vector3d up_g(0, 0, s_.gravity);
  const Eigen::Vector2d y = (acc_lp_world_ - up_g).head<2>() * (s_.gravity / acc_lp_world_.norm());
  Eigen::Matrix<double, 2, 3> h = skew(up_g).topRows<2>();
  // Successive low-passed values are correlated: one independent measurement per tau.
  const double r = sigma_mps2 * sigma_mps2 * (tau_s / dt);
  const Eigen::Matrix<double, kStateDim, 2> pht = p_.middleCols<3>(kT) * h.transpose();
  const Eigen::Matrix2d sm = h * pht.middleRows<3>(kT) + Eigen::Matrix2d::Identity() * r;
  const Eigen::Matrix<double, kStateDim, 2> k = pht.lazyProduct(sm.inverse());
  apply_correction(k * y);
  p_.noalias() -= k.lazyProduct(pht.transpose());
  p_ = 0.5 * (p_ + p_.transpose()).eval();
}

MagDecision InsFilter::update_mag_heading(const Eigen::Vector3d& m_body_ut, const Eigen::Quaterniond* q_at_sample,
                                          double span_s) {
  if (!mag_ref_) return MagDecision::kNone;
  const double n = m_body_ut.norm();
  if (!(n > 0.0) || std::abs(n - mag_ref_norm_) > s_.mag_norm_tol * mag_ref_norm_) {
    return MagDecision::kRejectedNorm;
  }
  const Eigen::Vector3d m_world = (q_at_sample ? *q_at_sample : x_.q) * m_body_ut;
  const double dip = std::asin(std::clamp(-m_world.z() / n, -1.0, 1.0));
  if (std::abs(dip - mag_ref_dip_) > s_.mag_dip_tol_rad) return MagDecision::kRejectedDip;
  // Heading error: angle from the measured horizontal field to the reference one (world frame).
  const double y = wrap_pi(mag_ref_heading_ - heading_of(m_world));
  // Jacobian of y with respect to the attitude error, evaluated at the reference field B:
  // y ~ -(g x B) . dtheta with g the gradient of the heading angle at B (docs/equations.md#mag).
  const Eigen::Vector3d& b = *mag_ref_;
  const double bh2 = b.x() * b.x() + b.y() * b.y();
  const Eigen::Vector3d grad(-b.y() / bh2, b.x() / bh2, 0.0);
  const Eigen::Vector3d h_theta = s_.mag_full_jacobian ? Eigen::Vector3d(-grad.cross(b)) : Eigen::Vector3d(0, 0, 1);
  const ErrorState pht = p_.middleCols<3>(kT) * h_theta;
  const double span = span_s > 0.0 ? span_s : s_.mag_sigma_interval_s;
  const double r = s_.mag_heading_sigma_rad * s_.mag_heading_sigma_rad * (s_.mag_sigma_interval_s / span);
  const double s = h_theta.dot(pht.segment<3>(kT)) + r;
  if (y * y / s > s_.mag_gate_chi2) return MagDecision::kRejectedInnovation;
  apply_correction(pht * (y / s));
  // Rank-one update P -= u u^T with u = pht / sqrt(s): symmetric entry by entry.
  const ErrorState u = pht / std::sqrt(s);
  p_.noalias() -= u * u.transpose();
  return MagDecision::kUsed;
}

}  // namespace nav4d::imu
