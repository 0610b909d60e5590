/// @file
/// @brief The paper's sensor-based 4D positioning (Section "Design of Sensor based
/// 4D-Navigation"): IMU -> orientation, velocity, translation -> Lorentz factor of the previous
/// step's velocity -> temporal translation (Eq. 8) and temporal-shifted angles (Eq. 11) -> 4D
/// position chi and the 10-DoF pose (Eq. 3), per sample. Streaming: push samples in timestamp
/// order, pop poses as they come. The batch function runs the same code.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <deque>
#include <functional>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "nav4d/core/enum_names.hpp"
#include "nav4d/core/frames.hpp"
#include "nav4d/imu/imu_types.hpp"
#include "nav4d/imu/ins_filter.hpp"
#include "nav4d/imu/pose4d.hpp"
#include "nav4d/imu/recording_source.hpp"
#include "nav4d/imu/stationary_detector.hpp"
#include "nav4d/spacetime/metric.hpp"
#include "nav4d/spacetime/rotation4.hpp"
#include "nav4d/spacetime/spacetime_pose.hpp"
#include "nav4d/spacetime/translation4.hpp"

namespace nav4d::imu {

/// What to do when the estimated speed reaches c.
enum class SuperluminalPolicy {
  kError,  ///< stop with SuperluminalError naming time, speed and c (default)
  kClamp,  ///< saturate the speed used for Gamma at (1 - 1e-6) c and flag the sample
};
inline constexpr EnumNames<SuperluminalPolicy, 2> kSuperluminalPolicyNames{
    {{SuperluminalPolicy::kError, "error"}, {SuperluminalPolicy::kClamp, "clamp"}}};

/// Estimation mode.
enum class EstimatorMode {
  kIns,   ///< full strapdown INS with zero-velocity updates (position, velocity, attitude)
  kAhrs,  ///< orientation only (attitude + gyro bias, gravity and magnetometer updates)
};
inline constexpr EnumNames<EstimatorMode, 2> kEstimatorModeNames{
    {{EstimatorMode::kIns, "ins"}, {EstimatorMode::kAhrs, "ahrs"}}};

struct PositionerSettings {
  InsSettings ins;
  StationarySettings stationary;
  double c = spacetime::kPaperSpeedOfLight;  ///< speed of light, m/s
  spacetime::TauReading tau = spacetime::TauReading::kGamma;
  SuperluminalPolicy superluminal = SuperluminalPolicy::kError;
  WorldFrame frame = WorldFrame::kEnu;
  EstimatorMode mode = EstimatorMode::kIns;
  double align_s = 1.0;             ///< stationary start used for the initial alignment, s
  bool use_mag = true;              ///< use the magnetometer when the recording has one
  int cov_block = 8;                ///< IMU samples per covariance step and update
  double gravity_sigma_mps2 = 0.1;  ///< residual linear acceleration after low-pass, m/s^2
  double gravity_tau_s = 3.0;       ///< time constant of the accelerometer low-pass, s
  /// Keep blocks with ||a| - g| above this out of the low-pass (infinity: keep all). The low-pass
  /// is a mean of the specific force in the world frame, where linear acceleration averages out;
  /// leaving its large values out biases that mean (a fast back-and-forth translation read as
  /// tilt: BROAD trial 18 went from 1.2 to 62 deg at 30 m/s^2), so the default keeps everything.
  double accel_reject_mps2 = std::numeric_limits<double>::infinity();
  /// INS mode: gravity (accelerometer low-pass) updates also while moving once the velocity has
  /// had no aiding (zero-velocity update or an aiding flag of kVelocityAidingFlags) for this long, s, so that an
  /// unaided velocity error cannot drag the attitude along (infinity: never; 0: always).
  double ins_gravity_after_unaided_s = 15.0;
  /// Accept gated-out zero-velocity updates after this long at rest (infinity: never, for a
  /// vehicle whose smooth cruise can look like rest).
  double zupt_force_s = 0.3;
  /// A gap in the IMU stream longer than this, s, is not integrated across (dead reckoning over
  /// minutes without data gives kilometres): the attitude is kept, the velocity reset to unknown
  /// (gap_speed_sigma_mps) and the position's uncertainty grown by that speed times the gap, and
  /// the run says so (PositionerStats::gaps_reset). Infinity: integrate across every gap.
  double max_gap_s = 1.0;
  double gap_speed_sigma_mps = 2.0;  ///< speed the platform may have had across such a gap, m/s
  bool zupt = true;                  ///< zero-velocity and zero-rate updates at detected rest
  /// Start from this state (ENU) instead of the stationary alignment, e.g. a ground-truth state
  /// for pure inertial integration. Its t_ns is ignored (the first sample's stamp is used).
  std::optional<NavState> initial_state;
  void validate() const;
};

/// Settings for a foot-mounted IMU (short stance phases, violent swings): a 50 ms detector window
/// with a 2-sample hold-in and noise levels that tolerate the foot's small stance motions.
[[nodiscard]] PositionerSettings foot_mounted_settings(PositionerSettings base = {});

/// Per-sample flags (bit set), written to trajectory4d.csv.
enum PoseFlag : std::uint32_t {
  kFlagAtRest = 1u << 0,         ///< the stationary detector says at rest
  kFlagZupt = 1u << 1,           ///< a zero-velocity update was applied at this sample
  kFlagAccelRejected = 1u << 2,  ///< gravity update skipped (linear acceleration detected)
  kFlagMagUsed = 1u << 3,        ///< a magnetometer heading update was applied
  kFlagMagRejected = 1u << 4,    ///< a magnetometer sample was rejected (disturbance)
  kFlagSuperluminal = 1u << 5,   ///< speed >= c, clamped (--superluminal clamp)
  kFlagAlignment = 1u << 6,      ///< sample inside the initial alignment window
  kFlagVision = 1u << 7,         ///< a visual fixed-point update was applied at this sample
  kFlagVisionLost = 1u << 8,     ///< a camera frame came but gave no usable update (inertial only)
  kFlagGnss = 1u << 9,           ///< a GNSS fix updated the filter at this sample
  kFlagGnssRejected = 1u << 10,  ///< a GNSS fix was gated out
  kFlagSpeed = 1u << 11,         ///< a vehicle speed (with the non-holonomic constraint) update
};
/// The flags of aiding updates that observe the velocity: they reset the unaided timer of
/// ins_gravity_after_unaided_s.
inline constexpr std::uint32_t kVelocityAidingFlags = kFlagVision | kFlagGnss | kFlagSpeed;

/// An aiding measurement (a reference that carries the IMU frame to the world: visual fixed
/// points, GNSS): called with the filter at the first covariance step at or after its time, with
/// the stamp of the state it sees; it applies its updates and returns the flags to set.
using AidingFn = std::function<std::uint32_t(InsFilter& filter, std::int64_t state_t_ns)>;

/// Builds the 4D quantities of consecutive navigation states (Eqs. 4, 8, 10, 11).
class Pose4DBuilder {
 public:
  explicit Pose4DBuilder(const PositionerSettings& settings);
  /// Next sample (ENU state); returns its Pose4D in the settings' frame. Throws
  /// SuperluminalError under SuperluminalPolicy::kError.
  Pose4D next(const NavState& x, std::uint32_t flags, double rest_statistic);
  /// The same, written into `out` (every field).
  void next(const NavState& x, std::uint32_t flags, double rest_statistic, Pose4D& out);

 private:
  PositionerSettings s_;
  Eigen::Matrix3d r_frame_enu_;
  Eigen::Quaterniond q_frame_enu_;
  bool first_ = true;
  std::int64_t t0_ns_ = 0;
  bool frame_is_enu_;
  Eigen::Vector3d prev_p_ = Eigen::Vector3d::Zero();
  double prev_speed_ = 0.0;
  double zeta_temporal_ = 0.0;
};

/// Diagnostics of one run, for summary.json.
struct PositionerStats {
  double imu_rate_hz = 0.0;  ///< nominal IMU rate the positioner was set up with
  std::size_t imu_samples = 0;
  std::size_t mag_samples = 0;
  std::size_t rest_samples = 0;
  std::size_t zupt_updates = 0;
  std::size_t zupt_rejected = 0;
  std::size_t zupt_forced = 0;  ///< accepted past the gate after zupt_force_s at rest
  std::size_t gravity_updates = 0;
  std::size_t accel_rejected = 0;
  std::size_t mag_used = 0;
  std::size_t mag_rejected = 0;
  std::size_t superluminal_clamped = 0;
  std::size_t gaps_reset = 0;        ///< IMU gaps longer than max_gap_s, not integrated across
  double longest_gap_reset_s = 0.0;  ///< the longest of them, s
  double align_accel_std = 0.0;      ///< per-sample accel std in the alignment window, m/s^2
  double align_gyro_std = 0.0;       ///< rad/s
  bool align_stationary = true;      ///< false if the start did not look stationary
  bool mag_available = false;
  std::string noise_source;  ///< "sensor.yaml", "default", "alignment window"
  /// What the positioner found suspicious, as sentences (summary.json's warnings): a start in
  /// motion without an initial state.
  std::vector<std::string> warnings;
};

/// Everything the backward smoother needs from one covariance step.
struct SmootherLogEntry {
  std::size_t last_sample = 0;  ///< index of the sample the step ends at
  NavState prior;               ///< nominal state before this step's updates
  NavState posterior;           ///< after them
  StateCov p_prior;
  StateCov p_posterior;
  StateCov phi;  ///< transition from the previous step to this one
};

/// The per-sample forward states and the per-step filter log a backward pass smooths.
struct SmootherHistory {
  std::vector<NavState> states;       ///< per sample, ENU
  std::vector<std::uint32_t> flags;   ///< per sample
  std::vector<double> statistics;     ///< per sample: the rest detector's statistic
  std::vector<SmootherLogEntry> log;  ///< per covariance step (last_sample: global sample index)
};

/// Rauch-Tung-Striebel smoothing of a positioner's history as it comes, in windows: whenever
/// window + overlap steps are buffered, the backward pass runs from the newest step and the
/// oldest `window` steps' samples are smoothed and given out; the overlap's steps stay for the
/// next window, so each sample's smoothed state sees at least `overlap` steps of its future.
/// A history that fits one window (window + overlap steps) is smoothed exactly as one pass over
/// all of it; memory is bounded by window + overlap steps whatever the length.
class WindowedSmoother {
 public:
  /// window_steps >= 1; overlap_steps >= 0 (SIZE_MAX window: one pass at the end).
  WindowedSmoother(const PositionerSettings& settings, std::size_t window_steps, std::size_t overlap_steps);
  /// Takes the positioner's new history (consecutive with what came before); appends the 4D poses
  /// of the samples it has finished to `out`.
  void add(SmootherHistory&& history, std::vector<Pose4D>& out);
  /// Smooths what is left and appends it to `out`.
  void finish(std::vector<Pose4D>& out);
  /// Windows smoothed so far (1 for a history that fitted one window).
  [[nodiscard]] std::size_t windows() const { return windows_; }

 private:
  void smooth_window(bool final, std::vector<Pose4D>& out);
  Pose4DBuilder builder_;
  std::size_t window_, overlap_;
  SmootherHistory buf_;
  std::size_t base_sample_ = 0;  ///< global index of buf_.states[0]
  struct Previous {
    NavState posterior;
    NavState smoothed;
  };
  std::optional<Previous> prev_;  ///< the last step given out, for the next window's first samples
  std::size_t windows_ = 0;
};

/// Streaming 4D positioner.
class Positioner4D {
 public:
  /// `rate_hz`: nominal IMU rate; `noise`: the sensor's noise model if known.
  Positioner4D(const PositionerSettings& settings, double rate_hz, std::optional<ImuNoise> noise = std::nullopt);
  /// Adds an IMU sample; stamps must increase strictly. Throws InvalidArgument otherwise.
  void push_imu(const ImuSample& s);
  /// Adds a magnetometer sample (any rate); pushed in timestamp order with the IMU samples.
  void push_mag(const MagSample& m);
  /// Adds an aiding measurement taken at t_ns; pushed in timestamp order with the IMU samples
  /// (before the first IMU sample at or after t_ns). The covariance step ends at that sample, so
  /// the measurement meets the state of its own time (within one IMU period).
  void push_aiding(std::int64_t t_ns, AidingFn fn);
  /// Processes what is buffered even if the alignment window is not full yet.
  void finish();
  /// Moves the poses produced so far into `out` (an empty `out` takes the buffer itself, no
  /// copy); returns how many.
  std::size_t drain(std::vector<Pose4D>& out);
  /// Room for n poses before the next drain (a batch run over a whole recording drains once).
  void reserve_output(std::size_t n);
  /// Keeps the per-sample ENU states and the per-step filter log (for smoothing).
  void keep_history(bool on) { keep_history_ = on; }
  [[nodiscard]] const std::vector<NavState>& state_history() const { return states_; }
  [[nodiscard]] const std::vector<std::uint32_t>& flag_history() const { return flags_; }
  [[nodiscard]] const std::vector<double>& statistic_history() const { return stats_hist_; }
  [[nodiscard]] const std::vector<SmootherLogEntry>& smoother_log() const { return log_; }
  /// Moves the history kept so far out (for a smoother that works as the run goes).
  void drain_history(SmootherHistory& out);
  [[nodiscard]] const PositionerStats& stats() const { return stats_; }
  [[nodiscard]] const PositionerSettings& settings() const { return s_; }

 private:
  void align();
  void process(const ImuSample& s);
  PositionerSettings s_;
  double rate_hz_;
  std::optional<ImuNoise> noise_;
  std::unique_ptr<InsFilter> filter_;
  std::unique_ptr<StationaryDetector> detector_;
  Pose4DBuilder builder_;
  std::vector<ImuSample> align_buf_;
  std::vector<MagSample> align_mag_;
  std::deque<MagSample> mag_queue_;
  /// The newest magnetometer sample waiting for the next covariance step, with the attitude of
  /// the first IMU sample at or after its stamp (the update compares the field with that
  /// attitude). One heading update per step: the gates and sigma are tuned to that rate, and
  /// consecutive samples carry nearly the same disturbance.
  struct PendingMag {
    MagSample m;
    Eigen::Quaterniond q_world_body;
  };
  std::optional<PendingMag> pending_mag_;
  std::deque<std::pair<std::int64_t, AidingFn>> aiding_;
  bool prev_rest_ = false;
  std::int64_t last_mag_update_t_ns_ = 0;
  bool have_mag_update_t_ = false;
  bool aligned_ = false;
  std::int64_t last_t_ns_ = 0;
  bool have_last_ = false;
  std::int64_t prev_processed_t_ns_ = 0;
  bool have_prev_processed_ = false;
  int block_count_ = 0;
  Eigen::Vector3d block_gyro_sum_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d block_acc_sum_ = Eigen::Vector3d::Zero();
  double block_dt_ = 0.0;
  bool block_rest_ = true;
  double rest_rejected_s_ = 0.0;
  double unaided_s_ = 0.0;  // time since the last velocity aiding (zero-velocity or kVelocityAidingFlags)
  double gravity_norm_ = 9.80665;
  std::size_t align_samples_left_ = 0;
  std::size_t sample_index_ = 0;
  std::vector<Pose4D> out_;
  bool keep_history_ = false;
  std::vector<NavState> states_;
  std::vector<std::uint32_t> flags_;
  std::vector<double> stats_hist_;
  std::vector<SmootherLogEntry> log_;
  PositionerStats stats_;
};

/// The result of a batch run.
struct Trajectory4D {
  std::vector<Pose4D> poses;
  PositionerStats stats;
  bool smoothed = false;
};

/// Progress callback: fraction done in [0, 1].
using ProgressFn = std::function<void(double)>;

/// Runs the positioner over a whole recording (IMU and magnetometer merged by time). With
/// `smooth`, a Rauch-Tung-Striebel pass over the error state follows (offline).
/// `before_sample` (optional) is called before each IMU sample is pushed, with the positioner and
/// the sample's stamp: where aiding references push their measurements (push_aiding).
using BeforeSampleFn = std::function<void(Positioner4D& positioner, std::int64_t next_t_ns)>;
[[nodiscard]] Trajectory4D run_positioning(const Recording& rec, const PositionerSettings& settings,
                                           bool smooth = false, const ProgressFn& progress = {},
                                           const BeforeSampleFn& before_sample = {});

/// The smoothing windows of a streaming run (run_positioning over a RecordingSource), in
/// covariance steps: 4096 steps (2.7 minutes at 200 Hz with cov_block 8) given out per window,
/// each seeing 1024 more (41 s) of its future; about 40 MB of filter log.
struct StreamSmoothing {
  std::size_t window_steps = 4096;
  std::size_t overlap_steps = 1024;
};

/// What a streaming run hands on as it goes: each chunk of the recording (its truth, for the
/// scores) and each batch of finished 4D poses, in time order.
struct StreamSinks {
  std::function<void(const Recording& chunk)> chunk;
  std::function<void(const std::vector<Pose4D>& poses)> poses;
};
/// The result of a streaming run: the positioner's statistics and the totals of what was read.
struct StreamRun {
  PositionerStats stats;
  bool smoothed = false;
  std::size_t smoothing_windows = 0;  ///< 1: smoothed as one pass over the whole recording
  std::size_t imu_samples = 0;
  std::size_t mag_samples = 0;
  std::size_t truth_samples = 0;
  std::size_t poses = 0;
};
/// Runs the positioner over a recording chunk by chunk, in memory bounded by the chunk, the
/// smoothing window and what the sinks keep. The poses are those of the batch run over the same
/// samples (with `smooth`, exactly so while the recording fits one smoothing window). The IMU rate
/// is the first chunk's. Throws InvalidArgument for fewer than 2 IMU samples.
[[nodiscard]] StreamRun run_positioning(RecordingSource& source, const PositionerSettings& settings, bool smooth,
                                        const StreamSinks& sinks, const ProgressFn& progress = {},
                                        const StreamSmoothing& smoothing = {});

}  // namespace nav4d::imu
