#pragma once
// Error-state (multiplicative) extended Kalman filter with zero-velocity, zero-angular-rate and
// magnetometer-heading aiding, and a Rauch-Tung-Striebel pass over each rest-to-rest segment:
// the state-of-the-art reference the thesis's HIKZ pipeline is measured against.
//
// Reference: J. Sola, "Quaternion kinematics for the error-state Kalman filter", 2017
// (arXiv:1711.02508), sec. 5 and 7 (the global-angular-error variant), and Skog et al. 2010 for
// the zero-velocity detector (zero_velocity_glrt.h).
//
//   nominal state   p_n, v_n, q_nb, b_a (accelerometer bias, b), b_g (gyro bias, b)
//   error state     dx = [dp, dv, dtheta, dba, dbg] (15), with the velocity error
//                   right-invariant, v_true = Exp(dtheta) v + dv (Barrau & Bonnabel 2017), so no
//                   measured specific force enters the covariance (docs/tilt-accuracy.md), and
//                   the attitude error in n:
//                   q_true = Exp(dtheta) (x) q_nb (Sola 2017 sec. 7, "global angular error"), so a
//                   yaw error is dtheta_z whatever the tilt, which keeps the heading update simple;
//                   the accelerometer-bias error is held in n too (dba_n = C_nb dba_b; the
//                   nominal b_a stays in b). At rest tilt and horizontal bias share one
//                   unobservable direction. With a body-frame bias error that direction
//                   depends on the estimated C, so each update that moves the estimate makes
//                   it look a little observable, and the filter, overconfident, then wandered
//                   along it (measured: 16-30 mrad of tilt in 10 s at rest with a 60 mg prior).
//                   In n it does not depend on the estimate (cf. the invariant EKF, Barrau &
//                   Bonnabel 2017, and Huang, Mourikis & Roumeliotis 2010 on EKF consistency)
//   measurements    ZUPT v_n = 0 when the GLRT says stance; ZARU omega_meas - b_g = C_bn w_ie
//                   (0 without Earth rate) when the angular-rate energy test says still; compass
//                   heading (yaw only) from the tilt-compensated magnetometer plus declination;
//                   zero MEAN velocity over a window in which the body vibrates in place without
//                   a stance (a structure ringing down, a machine that hums: see
//                   vibration_update and docs/vibration.md)
//
// Everything on the per-sample path uses fixed-size Eigen matrices: no allocation. The smoother's
// per-step records live in a vector that grows to the longest segment and is reused; its
// backward pass runs when the body leaves rest (one pass over the segment inside that on_imu
// call) and the smoothed estimates wait, O(run), until finish() copies them into the track.
#include <cstdint>
#include <string_view>
#include <vector>

#include "hikz/estimator.h"
#include "hikz/imu_noise.h"
#include "hikz/types.h"
#include "hikz/zero_velocity_glrt.h"

namespace hikz {

struct EskfSettings {
  // --- Process noise. Densities are one-sided, as datasheets give them (imu_noise.h); the
  // filter uses the two-sided PSD N^2/2 per axis. MPU-9250 datasheet PS-MPU-9250A-01 rev. 1.1.
  /// Accelerometer white noise, m/s^2/sqrt(Hz): 300 ug/sqrt(Hz).
  double accel_noise_density = mpu9250::kAccelNoiseDensity;
  /// Gyroscope white noise, rad/s/sqrt(Hz): 0.01 deg/s/sqrt(Hz).
  double gyro_noise_density = mpu9250::kGyroNoiseDensity;
  /// Accelerometer bias random walk, m/s^3/sqrt(Hz) (bias std grows as this * sqrt(t)). Not in
  /// the datasheet: 3e-4 puts 0.1 mg of drift in 10 s, the order of the bias instability that
  /// Allan-variance studies of MPU-6050/9250 parts report (0.05-0.1 mg).
  double accel_bias_random_walk = 3e-4;
  /// Gyro bias random walk, rad/s^2/sqrt(Hz): 2e-5 gives 13 deg/h in 10 s, the order of the
  /// 10-30 deg/h bias instability reported for these parts.
  double gyro_bias_random_walk = 2e-5;

  // --- Initial uncertainty (the rest window provides the mean; these bound what it cannot see).
  /// Horizontal accelerometer bias before the run, m/s^2: the datasheet's +-60 mg zero-g
  /// tolerance taken as one sigma. At rest it is indistinguishable from tilt, so the initial
  /// covariance correlates the two exactly (see on_initialise); rotation separates them.
  double accel_bias_initial_sigma = mpu9250::kAccelZeroGTolerance;
  /// Yaw uncertainty when the rest window has no magnetometer: the navigation frame is then
  /// defined by the initial heading, so the error is zero by definition; this only keeps P
  /// positive definite for the smoother.
  double yaw_initial_sigma_no_mag_rad = 1e-6;
  /// Position and velocity at the first sample are zero by definition (position is relative to
  /// the start, the run starts at rest); positive definiteness only.
  double position_initial_sigma_m = 1e-6;
  double velocity_initial_sigma_mps = 1e-4;

  // --- Zero-velocity and zero-angular-rate updates.
  /// The detector, with its adaptive threshold on (ZeroVelocityGlrtSettings::adaptive_threshold):
  /// a foot's stance rolls, and a gamma calibrated on a still rest refused 85-100 % of the
  /// stances of a walk. The adapted gamma alone also passes a pendulum near its turning points
  /// and a slowly accelerating table; the filter refuses those with what a detector cannot know,
  /// its own attitude (zupt_vertical_gate) and velocity (zupt_gate_chi2 with the scale-factor
  /// bound).
  ZeroVelocityGlrtSettings detector = [] {
    ZeroVelocityGlrtSettings d;
    d.adaptive_threshold = true;
    return d;
  }();
  /// Calibrate the detector's sigmas, g, gyro bias and thresholds from the run's rest window
  /// (ZeroVelocityGlrt::calibrate_from_rest); false keeps the detector settings as given.
  bool calibrate_detector_from_rest = true;
  /// ZUPT pseudo-measurement noise, m/s: what a table "at rest" still does (stepper detent
  /// ringing, the detector's W-sample latency at the end of a move), a few mm/s.
  double zupt_velocity_sigma_mps = 0.01;
  /// A ZUPT is refused when its normalised innovation squared exceeds this (chi-square, 3 dof,
  /// p = 0.001). An accelerometer-based detector cannot see constant velocity (the middle of a
  /// minimum-jerk move, a trapezoidal cruise); the filter's own velocity can.
  double zupt_gate_chi2 = 16.27;
  /// The detector's rest reference (ZeroVelocityGlrt) is renewed when, for this long without a
  /// break, it alone refused windows as still as the rest window while the filter's velocity
  /// passed the ZUPT gate above, s; <= 0 never. A reference can be wrong at rest: taken while a
  /// foot still rolled onto the floor, it refused the whole final standstill of a walk (T at the
  /// noise floor, T_ref above its gamma; and only an accepted stance renews a reference): 6 s of
  /// free inertial drift, 0.17 m of height (OpenShoe walk 3). What the reference is for, a smooth
  /// acceleration that Skog's test passes, builds a velocity the gate refuses within a fraction
  /// of this: 0.05 m/s^2 (the accelerometer's noise per sample, about the least the reference
  /// sees) makes 0.1 m/s in 2 s, the gate's bound at rest is a few cm/s.
  double reference_renew_after_s = 2.0;
  /// Scale-factor (sensitivity) tolerances, fraction: the MPU-9250 datasheet's +-3 % for both
  /// sensors, taken as one sigma. They are errors proportional to the signal, constant over a
  /// stride, so the velocity error they cause grows linearly with the motion since the last ZUPT,
  /// not as a random walk; the filter's white-noise P does not hold it, and the ZUPT gate adds it
  /// (see zero_velocity_update).
  double accel_scale_factor_sigma = 0.03;
  double gyro_scale_factor_sigma = 0.03;
  /// Apply the gate only while the detector holds a rest reference, i.e. the body has not turned
  /// since its last stance. Before the scale-factor bound this was the only way to let a walk's
  /// stances through; it also lets a pendulum's glides through, so it stays off.
  bool zupt_gate_only_without_rotation = false;
  /// After this long of uninterrupted stance decisions the ZUPT is applied even if gated, so a
  /// filter that has become overconfident cannot lock itself out of zero-velocity aiding for
  /// good. It must be longer than any constant-velocity cruise the tables perform: the whole
  /// 0.2 m travel at a slow 0.05 m/s is a 4 s cruise (1 s was too short: a 0.1 m/s S-curve move
  /// cruises for 1 s, and forcing its ZUPT zeroed a true 0.1 m/s).
  double zupt_force_after_s = 5.0;
  /// A stance must have lasted this long before its ZUPTs begin, s. Any test on specific force
  /// passes a body whose velocity is constant over the detector's window, and a structure that
  /// rings after a shake glides like that near its velocity peaks: measured at the end of the
  /// 6.25 Hz ramp-out, the top floor passed as stance for 10 ms at 36 mm/s, and the velocity gate
  /// could not refuse it (sqrt(P_v + R) was 17 mm/s after 5 s of shaking); that one ZUPT moved
  /// the position by -48 mm. A stop on these tables lasts seconds, so waiting one more detector
  /// window (W = 25 samples, 50 ms: the specific force then matched rest over 100 ms) costs a rest
  /// nothing but its first 50 ms of ZUPTs, and refuses glides shorter than that.
  double zupt_min_stance_s = 0.05;
  /// Vertical-consistency gate on stance (see vertical_consistent in eskf.cpp): a stance
  /// decision is refused for ZUPT unless the window's mean specific force, rotated to n with the
  /// filter's attitude, is vertical within the attitude/bias covariance, the accelerometer noise
  /// and stance_accel_sigma_mps2 (chi-square, 2 dof).
  bool zupt_vertical_gate = true;
  /// chi-square, 2 dof, p = 0.001: a true stance is refused once in a thousand windows.
  double zupt_vertical_gate_chi2 = 13.82;
  /// Horizontal acceleration a stance may have, m/s^2, one sigma; <= 0 derives it: the
  /// acceleration that, held over the detector's window, changes the velocity by the ZUPT's own
  /// noise, zupt_velocity_sigma_mps / (W dt) (0.1 m/s^2 at W = 25 and 250 Hz). A smaller one the
  /// ZUPT cannot tell from zero velocity anyway; a larger one it would wrongly zero.
  double stance_accel_sigma_mps2 = 0.0;
  /// ZARU noise per sample, rad/s; <= 0 takes the gyro's per-sample sigma (from the rest
  /// window when the detector is calibrated, else from gyro_noise_density at the sample rate).
  double zaru_rate_sigma_radps = 0.0;
  /// ZARU gate (chi-square, 3 dof, p = 0.001).
  double zaru_gate_chi2 = 16.27;

  // --- Vibration in place: the zero-mean-velocity update (docs/vibration.md).
  /// A body that vibrates about a fixed point (a structure ringing down after a shake, a machine
  /// at rest that hums) has no instant of zero velocity the GLRT could find, and the filter would
  /// navigate it unaided (measured: 10 s on the 4.87 Hz shaker, 0.14 m of drift). Its velocity
  /// averages to zero over whole cycles, though: over a window of T s with no ZUPT, no turn
  /// beyond gyro noise (bias_frame_rotation) and no time gap, the filter's own estimate of the
  /// window's MEAN velocity, m = v(t) - (w(t) - mean w) with w the window's integral of
  /// C (f - b_a) + g, is measured as zero, with a noise set by the window's own displacement
  /// about its mean (the residual of a non-integer number of cycles) and the sensors' noise
  /// inside the window. false: no such update (the filter as it was without it).
  bool vibration_update = true;
  /// T, s: the window is closed and judged after this long, then a new one starts. Several
  /// periods of the vibrations it is for: with vibration_min_cycles = 3 a 2 s window takes
  /// 1.5 Hz and up (a two-storey frame's first mode, 3.4 Hz here, has 6.8 cycles in it). The
  /// residual of a non-integer number of cycles, a displacement over T, falls as 1 / T; the
  /// unaided drift between two updates grows with T.
  double vibration_window_s = 2.0;
  /// The window's motion must go back and forth at least this many times: Rice's mean frequency
  /// of its velocity excursion u, omega = sqrt(var(a) - sigma_a^2) / rms(u), times T / (2 pi),
  /// after a test that var(a) exceeds the accelerometer's noise at all. A move is one excursion
  /// (measured 0.7-1.0 on the thesis's 0.2 m moves, 2.3 for a 0.25 s step into a cruise), a
  /// cruise none (its acceleration is noise); any vibration with 3 periods in T passes.
  double vibration_min_cycles = 3.0;
  /// Both gates of the window, chi-square, 3 dof, p = 0.001. The trend gate: the window's
  /// velocity excursion may not rise or fall (least-squares slope, i.e. a mean acceleration)
  /// beyond what the vibration's own cycles, the filter's tilt/bias covariance and the
  /// accelerometer noise explain, which refuses a speed-up or a slow-down that vibrates. The
  /// velocity gate: the normalised innovation of the update itself, which refuses a cruise at
  /// constant speed while the filter's velocity is known well enough: no test on the IMU's
  /// signals can tell a cruise that vibrates from vibration in place.
  double vibration_gate_chi2 = 16.27;

  // --- Magnetometer heading.
  bool use_magnetometer = true;
  /// Heading noise per magnetometer sample, rad (3 deg): residual hard/soft iron, the table's
  /// steel and motor fields dominate the AK8963's 0.15 uT/LSB noise (0.4 deg on 24 uT
  /// horizontal field); errors that are correlated in time, so not tighter than this.
  double mag_heading_sigma_rad = 3.0 * mpu9250::kDegToRad;
  /// Reject when | |m| - F | > tolerance * F (F = NavigationContext::field_strength_T, if > 0, and
  /// the rest window's own field), or when the dip differs from the rest window's by more than
  /// asin(tolerance) (the direction change of a disturbance of that size).
  double mag_field_tolerance = 0.15;
  /// Reject when the heading innovation's NIS exceeds this (chi-square, 1 dof, p = 0.001).
  double mag_gate_chi2 = 10.83;
  /// After this long of innovation-gate rejections with a plausible field, accept again with the
  /// yaw variance widened to the innovation (recovers from a heading the gate would lock out).
  double mag_reacquire_after_s = 2.0;
  /// Correlation time of the compass's heading error, s; <= 0 derives it (on_initialise): the
  /// time the gyro's modelled heading error takes to grow to mag_heading_sigma_rad. The compass
  /// then weighs in as that correlated error allows (see on_mag).
  double mag_error_correlation_s = 0.0;
  /// No heading from a field this close to vertical in the level frame (|m_h| / |m| below it).
  double mag_min_horizontal_fraction = 0.05;

  // --- Earth rotation (Sola 2017 leaves it out; Groves 2013 ch. 5 has the terms). 15 deg/h is
  // below what an MPU-9250 resolves over a bench run (bias instability ~10-30 deg/h), and
  // projecting it needs an absolute heading; off by default, then the rest-window gyro mean
  // simply absorbs it into the bias.
  bool model_earth_rate = false;

  // --- Smoothing.
  /// Backward RTS pass over each rest-to-rest segment in finish().
  bool smoothing = true;
  /// A segment longer than this is closed without waiting for rest (memory bound: each step
  /// stores three 15x15 matrices, 5.4 kB, so 30 s at 500 Hz is 81 MB).
  double max_segment_s = 30.0;
  /// The bias-frame rotation is held back while it is within what gyro white noise could have
  /// produced; this is the probability that noise alone ever crosses that boundary during the
  /// whole run, however many "rotating" stretches it has and however long (a first-passage and
  /// union bound, eskf.cpp bias_frame_rotation).
  double rotation_gate_false_alarm = 0.01;
  /// A segment ends this long after the zero-velocity updates of the next rest began; the rest of
  /// that rest keeps its forward estimates (already pinned by the ZUPTs), s.
  double smoothing_settle_s = 1.0;
  /// Rest kept before each departure, so the segment starts anchored in the rest and covers the
  /// detector's late samples of a slow onset, s.
  double smoothing_lead_s = 0.5;
};

/// The nominal (total) state.
struct EskfNominalState {
  Vec3 p_n = Vec3::Zero();
  Vec3 v_n = Vec3::Zero();
  Quat q_nb = Quat::Identity();
  Vec3 b_a = Vec3::Zero();  ///< accelerometer bias, body frame, m/s^2
  Vec3 b_g = Vec3::Zero();  ///< gyroscope bias, body frame, rad/s
};

/// What the newest IMU step did, for diagnosis (NIS = normalised innovation squared, y^T S^-1 y).
struct EskfStepDiagnostics {
  ZeroVelocityDecision detector{};
  bool zupt_tried = false, zupt_applied = false;
  bool zaru_tried = false, zaru_applied = false;
  double zupt_nis = 0.0, zaru_nis = 0.0;
  double vertical_nis = 0.0;       ///< of the stance's vertical-consistency test (0: not formed)
  bool vertical_refused = false;   ///< a stance the vertical-consistency gate refused
  bool reference_renewed = false;  ///< the detector's rest reference was renewed on this step
  double mag_nis = 0.0;            ///< of the newest magnetometer heading innovation
  std::size_t mag_tried = 0;       ///< magnetometer heading innovations formed so far
  // The zero-mean-velocity update (set on the step that closed a vibration window).
  bool vibration_window_closed = false;  ///< a window spanned vibration_window_s and was judged
  bool vibration_tried = false;          ///< it passed the oscillation tests: the update was formed
  bool vibration_applied = false;
  double vibration_trend_nis = 0.0;  ///< of the window's acceleration trend (0: not formed)
  double vibration_nis = 0.0;
  double vibration_cycles = 0.0;       ///< the closed window's back-and-forth count (Rice)
  double vibration_accel_ratio = 0.0;  ///< its var(a) over the noise's, summed over the axes
};

class EskfEstimator final : public Estimator {
 public:
  static constexpr int kN = 15;
  using Mat15 = Eigen::Matrix<double, kN, kN>;
  using Vec15 = Eigen::Matrix<double, kN, 1>;
  /// Offsets of the error-state blocks.
  static constexpr int kP = 0, kV = 3, kTheta = 6, kBa = 9, kBg = 12;

  explicit EskfEstimator(const EskfSettings& settings = {});

  std::string_view name() const override { return "eskf"; }
  /// Runs the backward pass over the last segment and writes the smoothed values into track
  /// (entries matched by time; entries flagged kFlagInvalidInput are left alone).
  void finish(std::vector<Estimate>& track) override;

  const EskfSettings& settings() const { return settings_; }
  const EskfNominalState& state() const { return x_; }
  const Mat15& covariance() const { return P_; }
  const GlrtRestCalibration& detector_calibration() const { return detector_cal_; }
  /// True when the rest window gave an absolute heading (magnetometer aiding is active).
  bool heading_aided() const { return heading_aided_; }
  std::size_t zupt_count() const { return zupt_count_; }
  std::size_t zaru_count() const { return zaru_count_; }
  std::size_t mag_update_count() const { return mag_updates_; }
  /// Zero-mean-velocity updates applied (vibration_update).
  std::size_t vibration_update_count() const { return vibration_count_; }
  std::size_t smoothed_segment_count() const { return segments_smoothed_; }
  const EskfStepDiagnostics& diagnostics() const { return diagnostics_; }
  const ZeroVelocityGlrt& detector() const { return detector_; }

 protected:
  void on_initialise(const RestWindow& rest) override;
  Estimate on_imu(const ImuSample& s, double dt_s) override;
  bool on_mag(const MagSample& s) override;
  bool uses_magnetometer() const override { return settings_.use_magnetometer; }

 private:
  struct StepRecord {
    double t_s = 0.0;
    std::uint32_t flags = 0;
    Mat15 F = Mat15::Identity();  ///< error transition from the previous step's posterior
    EskfNominalState x_prior, x_post;
    Mat15 P_prior = Mat15::Zero(), P_post = Mat15::Zero();
  };

  void predict(const ImuSample& s, double dt_s, bool not_rotating, Mat15& F);
  Mat3 bias_frame_rotation(const Mat3& step_rotation, bool not_rotating, double dt_s);
  template <int M>
  bool update(const Eigen::Matrix<double, M, 1>& innovation, const Eigen::Matrix<double, M, kN>& H,
              const Eigen::Matrix<double, M, M>& R, double gate_chi2, bool update_biases = true);
  void inject(const Vec15& dx);
  bool zero_velocity_update(bool force);
  /// NIS of a zero-velocity measurement against P's velocity block, the ZUPT's noise and the
  /// scale-factor bound; infinity when the innovation covariance is not positive definite.
  double zupt_velocity_nis() const;
  void push_vertical_residual(const ImuSample& s);
  bool vertical_consistent();
  bool zero_rate_update(const ImuSample& s);
  void reset_vibration_window();
  void accumulate_vibration_window(const ImuSample& s, double dt_s);
  bool vibration_window_update();
  Vec3 earth_rate_n() const;
  bool field_matches_rest(const Vec3& m_n) const;
  Estimate make_estimate(double t_s, const EskfNominalState& x, std::uint32_t flags) const;
  void close_segment();

  EskfSettings settings_;
  ZeroVelocityGlrt detector_;
  GlrtRestCalibration detector_cal_{};
  EskfNominalState x_{};
  Mat15 P_ = Mat15::Identity();
  double q_accel_ = 0.0, q_gyro_ = 0.0, q_accel_bias_ = 0.0, q_gyro_bias_ = 0.0;  // PSDs
  double zaru_sigma_ = 0.0;
  double gyro_sigma_per_sample_ = 0.0;        ///< rest-window gyro noise, rad/s
  Mat3 pending_rotation_ = Mat3::Identity();  ///< step rotations not yet applied to dba_n
  std::size_t pending_steps_ = 0;
  std::size_t rotation_stretches_ = 0;  ///< "rotating" stretches since initialise
  double pending_time_s_ = 0.0;         ///< time spanned by pending_rotation_, s
  double pending_noise_var_ = 0.0;      ///< gyro-noise variance of pending_rotation_'s angle, rad^2
  bool heading_aided_ = false;
  bool have_prev_ = false;
  ImuSample prev_{};
  double stance_since_s_ = 0.0;
  bool in_stance_ = false;
  bool prev_zupt_ = false;
  std::uint32_t pending_flags_ = 0;
  double mag_rejected_since_s_ = -1.0;
  double reference_refused_since_s_ = -1.0;  ///< see EskfSettings::reference_renew_after_s
  double last_mag_t_s_ = -1.0;
  double mag_correlation_s_ = 0.0;
  double rest_field_T_ = 0.0;  ///< |m| of the rest window's mean field (0: none)
  double rest_dip_rad_ = 0.0;  ///< its dip in the level frame
  std::size_t zupt_count_ = 0, zaru_count_ = 0, mag_updates_ = 0, segments_smoothed_ = 0;
  std::size_t max_segment_steps_ = 0;
  std::vector<StepRecord> records_;
  bool rest_settled_ = false;
  std::vector<StepRecord> lead_;  ///< ring of the newest rest samples while a rest is settled
  std::size_t lead_head_ = 0, lead_size_ = 0;
  StepRecord* current_ = nullptr;  ///< the record of the newest IMU step
  std::vector<Estimate> smoothed_;
  // Horizontal part of C_nb (f - b_a) of the newest W samples (vertical-consistency gate), a
  // ring allocated at initialisation, and its running sum.
  std::vector<Eigen::Vector2d> vertical_ring_;
  std::size_t vertical_next_ = 0, vertical_count_ = 0;
  double stance_accel_sigma_ = 0.0;
  double motion_tilt_sigma_ = 0.0;  ///< scale-factor tilt bound since the last ZUPT, rad
  double motion_vel_sigma_ = 0.0;   ///< scale-factor velocity bound since the last ZUPT, m/s
  double accel_sigma_per_sample_ = 0.0;
  EskfStepDiagnostics diagnostics_{};
  double last_nis_ = 0.0;
  bool rotation_applied_ = false;  ///< the newest step applied a real turn to the bias error
  // The vibration window: time-weighted running sums over the samples since it opened, with
  // a = C_nb (f - b_a) + g_n, w its integral (the velocity excursion) and s the integral of w,
  // tau = time since the window opened. O(1) per sample, nothing stored per sample.
  struct VibrationWindow {
    std::size_t samples = 0;
    double T = 0.0, sum_tau = 0.0, sum_tau2 = 0.0;
    Vec3 a_prev = Vec3::Zero(), w = Vec3::Zero(), s = Vec3::Zero();
    Vec3 sum_a = Vec3::Zero(), sum_a2 = Vec3::Zero();
    Vec3 sum_w = Vec3::Zero(), sum_w2 = Vec3::Zero(), sum_w_tau = Vec3::Zero();
    Vec3 sum_s = Vec3::Zero(), sum_s2 = Vec3::Zero(), sum_s_tau = Vec3::Zero();
  };
  VibrationWindow vib_{};
  std::size_t vibration_count_ = 0;
};

}  // namespace hikz
