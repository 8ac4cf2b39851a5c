#pragma once
// Zero-velocity detection with the SHOE / GLRT test of Skog, Handel, Nilsson and Rantakokko,
// "Zero-velocity detection - an algorithm evaluation", IEEE Trans. Biomed. Eng. 57(11), 2010,
// and its angular-rate-energy (ARE) test for "not rotating".
//
// Over a window of W samples (Skog 2010, eq. 11 and the ARE test, sec. III):
//   T   = 1/W sum_k ( |f_k - g f_bar/|f_bar||^2 / sigma_a^2 + |omega_k - b_g|^2 / sigma_g^2 )
//   T_g = 1/W sum_k |omega_k - b_g|^2 / sigma_g^2
// stance (zero velocity) when T < gamma; still (zero angular rate) when T_g < gamma_g.
// f_bar is the window mean of f, so the accelerometer term ignores where gravity points and
// measures only deviation from a constant specific force of magnitude g. The gyro bias b_g is
// removed before the energy is taken: an uncalibrated MPU-9250 has up to 5 deg/s of zero-rate
// output, 30x its per-sample noise, which would otherwise hide every rest.
//
// Thresholds. Under rest with white Gaussian noise of the stated sigmas, W*T is close to
// chi-square with 6W - 2 degrees of freedom (3W accelerometer terms, less the 2 spent estimating
// the direction of f_bar, plus 3W gyro terms) and W*T_g is chi-square with 3W. A threshold of
// "mean + k std" of that law misses a fraction of rest windows set by k (k = 3: about 0.5 %,
// the law is right-skewed). calibrate_from_rest() replaces the model with the run's own rest
// window: sigma_a, sigma_g, g and b_g from the rest samples, then gamma = mean + k std of T
// over all full windows of the rest span, never below the chi-square model value (so a short or
// unusually quiet rest window cannot make the detector refuse every rest).
//
// Rest reference (an addition to Skog 2010, on by default). Because T re-estimates the gravity
// direction in every window, a smooth move without rotation, the linear table's, looks to it
// exactly like a tilt: measured on a 0.2 m minimum-jerk move, 99.7 % of the observably
// accelerating samples passed as stance. Foot-mounted IMUs, which Skog's test was made for,
// never move that gently. So the detector also remembers the mean specific force of the last
// stance (f_ref), carries it along with the gyro (f_ref <- dR^T f_ref), and asks for
//   T_ref = 1/W sum_k |f_k - f_ref|^2 / sigma_a^2 < gamma_ref
// as well. The accelerometer bias inside f_ref does not rotate with the body, so after a
// rotation theta the reference is off by up to theta |b_h|; it is dropped once the rotation
// passes reference_max_rotation_rad, and then Skog's test alone decides until the next stance
// acquires a new one. Constant velocity (a cruise, or the middle of a minimum-jerk move where the
// acceleration crosses zero) is invisible to any test on specific force; the ESKF's velocity
// gate takes care of it.
#include <algorithm>
#include <array>
#include <cstddef>
#include <span>
#include <vector>

#include "hikz/imu_noise.h"
#include "hikz/types.h"

namespace hikz {

struct ZeroVelocityGlrtSettings {
  /// W: 25 samples = 50 ms at 500 Hz. The statistic's spread falls as 1/sqrt(W), so small table
  /// motions stand out better with a longer window; it must stay short against the shortest
  /// feature to detect (a 0.5 s table move, the 112 ms period of the 8.92 Hz shake).
  std::size_t window_samples = 25;
  /// Per-sample accelerometer noise, m/s^2: MPU-9250 300 ug/sqrt(Hz) over 250 Hz = 0.0465.
  double sigma_a_mps2 = per_sample_sigma(mpu9250::kAccelNoiseDensity, mpu9250::kImuRateHz);
  /// Per-sample gyroscope noise, rad/s: 0.01 deg/s/sqrt(Hz) over 250 Hz = 2.76e-3 (0.158 deg/s).
  double sigma_g_radps = per_sample_sigma(mpu9250::kGyroNoiseDensity, mpu9250::kImuRateHz);
  /// Specific-force magnitude at rest, m/s^2 (calibration takes |mean f| of the rest window,
  /// which also absorbs the accelerometer's scale-factor error along gravity).
  double gravity_mps2 = mpu9250::kStandardGravity;
  /// Gyro bias removed before the energy test, rad/s (calibration: rest-window mean).
  Vec3 gyro_bias_radps = Vec3::Zero();
  /// k of "gamma = mean + k std" (model or rest window).
  double threshold_k_sigma = 3.0;
  /// gamma for T; <= 0 derives it from the chi-square model (glrt_model_threshold).
  double stance_threshold = 0.0;
  /// gamma_g for T_g; <= 0 derives it from the chi-square model (are_model_threshold).
  double still_threshold = 0.0;
  /// Require T_ref < gamma_ref as well (see the file comment).
  bool use_rest_reference = true;
  /// Rotation after which the reference is dropped, rad: theta |b_h| <= sigma_a with the
  /// datasheet's 60 mg horizontal bias tolerance and the default sigma_a gives 0.079 rad.
  double reference_max_rotation_rad =
      per_sample_sigma(mpu9250::kAccelNoiseDensity, mpu9250::kImuRateHz) /
      mpu9250::kAccelZeroGTolerance;
  /// The reference is a running mean over at most this many stance samples (1 s at 500 Hz), so
  /// that it follows a bias drifting with temperature.
  std::size_t reference_max_samples = 500;
  /// Adapt gamma to the recording (see ZeroVelocityGlrt::adapt_threshold): the rest-window value
  /// is the floor, never the ceiling. Off by default for the detector alone: measured on the
  /// simulated table motions it lets 87 of 3680 observably moving samples pass as stance
  /// (precision 0.983 < 0.99), and it calls a pendulum's turning points stance. eskf turns it on
  /// and refuses those with its attitude and velocity (EskfSettings::detector). A foot's stance or
  /// a hand's pause is not a table's rest: the foot still rolls (0.1-0.3 rad/s, 40-100x a MEMS
  /// gyro's noise), so a gamma calibrated on a still rest refused 85-100 % of the stances of a walk
  /// (Skog et al. 2010 and OpenShoe tune gamma per gait; Wagstaff, Peretroukhin & Kelly 2017 adapt
  /// it to the motion).
  bool adaptive_threshold = false;
  /// Memory of the statistic's distribution, s: long against a gait cycle or a table move (1-2 s),
  /// so a dozen of them shape it, short against a change of activity (minutes).
  double adaptive_memory_s = 20.0;
  /// The two populations (still, moving) must differ by this much in log10 T for the split to be
  /// trusted: white noise moves T by a factor < 2 between windows (chi-square, W >= 3), a step or
  /// a move by 10^2-10^5. One decade is far from both.
  double adaptive_min_separation_decades = 1.0;
  /// Each population must hold at least this fraction of the (forgetting) weight: a recording
  /// that is all rest or all motion has no second population to split from.
  double adaptive_min_class_fraction = 0.1;
  /// Floors for sigmas estimated from rest: one quantisation step of the most sensitive range.
  double min_sigma_a_mps2 = quantisation_sigma(mpu9250::kAccelLsb);
  double min_sigma_g_radps = quantisation_sigma(mpu9250::kGyroLsb);
};

/// The decision about one sample.
struct ZeroVelocityDecision {
  double t_s = 0.0;
  double statistic = 0.0;            ///< T (SHOE/GLRT)
  double rate_statistic = 0.0;       ///< T_g (angular-rate energy)
  double reference_statistic = 0.0;  ///< T_ref (0 while there is no reference)
  bool reference_valid = false;      ///< a rest reference took part in the decision
  bool stance = false;               ///< T < gamma: zero velocity
  bool still = false;                ///< T_g < gamma_g: zero angular rate
  bool window_full = false;          ///< false while fewer than W samples have been seen
  /// The window is as still as the rest window (T below the rest-window gamma, T_g below gamma_g)
  /// and only the reference refused it: a rest whose reference is wrong, or a smooth move.
  bool refused_by_reference = false;
};

/// First and second moments of a rest window's IMU samples.
struct RestImuStatistics {
  std::size_t samples = 0;
  Vec3 mean_specific_force_b = Vec3::Zero();
  Vec3 mean_omega_b = Vec3::Zero();
  /// Per-sample noise, pooled over the three axes (mean of the per-axis unbiased variances).
  double sigma_a_mps2 = 0.0;
  double sigma_g_radps = 0.0;
};

/// Moments of a rest window; throws EstimatorError when it holds fewer than 2 samples.
RestImuStatistics summarise_rest(std::span<const ImuSample> rest);

/// What calibrate_from_rest() derived.
struct GlrtRestCalibration {
  RestImuStatistics rest;
  double rest_statistic_mean = 0.0;  ///< mean of T over the full windows of the rest span
  double rest_statistic_std = 0.0;
  std::size_t rest_windows = 0;  ///< 0 when the rest span was shorter than W
  double stance_threshold = 0.0;
  double still_threshold = 0.0;
};

/// gamma = E[T] + k std[T] with W T ~ chi2(6W - 2): ((6W-2) + k sqrt(2 (6W-2))) / W.
double glrt_model_threshold(std::size_t window_samples, double k_sigma);
/// gamma_g = E[T_g] + k std[T_g] with W T_g ~ chi2(3W).
double are_model_threshold(std::size_t window_samples, double k_sigma);
/// gamma_ref for a reference averaged over n samples: the reference's own error e ~ N(0,
/// sigma_a^2/n) is common to the window, so E[W T_ref] = 3W (1 + 1/n) and
/// var[W T_ref] = 6W + 12W/n + 6W^2/n^2.
double reference_model_threshold(std::size_t window_samples, std::size_t reference_samples,
                                 double k_sigma);

/// T and T_g over one window (any order of samples), for the given settings.
struct GlrtStatistics {
  double statistic = 0.0;
  double rate_statistic = 0.0;
};
GlrtStatistics glrt_statistics(std::span<const ImuSample> window,
                               const ZeroVelocityGlrtSettings& settings);

/// Causal, streaming detector.
///
/// update() decides about the newest sample from the last W samples (window end, not Skog's
/// centre); the rest reference is updated on every stance decision. Motion onset therefore shows at
/// once (one strong sample lifts the window's sum), and the end of a motion shows W - 1 samples
/// late (the window must have emptied of motion): the decision for the window's centre comes out (W
/// - 1) / 2 samples late, and errs towards "moving", which is the safe side for ZUPT.
/// Allocation-free after construction.
class ZeroVelocityGlrt {
 public:
  explicit ZeroVelocityGlrt(const ZeroVelocityGlrtSettings& settings = {});

  /// Replaces sigma_a, sigma_g, g, b_g and both thresholds with values from a rest window
  /// (see the file comment). Throws EstimatorError when rest holds fewer than 2 samples.
  GlrtRestCalibration calibrate_from_rest(std::span<const ImuSample> rest);

  ZeroVelocityDecision update(const ImuSample& s);
  /// Forgets the window and the rest reference; keeps the calibration.
  void reset();
  /// Forgets the rest reference only (e.g. after a time gap, over which the body may have turned
  /// unseen); keeps the window and the calibration.
  void forget_reference();
  /// Drops the rest reference and takes the next still window's mean in its place, keeping the
  /// window (a filter that knows the body is at rest renews a reference that refuses it).
  void renew_reference();
  /// Lets a filter keep the removed gyro bias current (bias drifts with temperature).
  void set_gyro_bias(const Vec3& b_g) { settings_.gyro_bias_radps = b_g; }

  const ZeroVelocityGlrtSettings& settings() const { return settings_; }
  double stance_threshold() const { return stance_threshold_; }
  /// The gamma in use now: stance_threshold() or the adapted value above it.
  double current_stance_threshold() const {
    return std::max(stance_threshold_, adapted_threshold_);
  }
  double still_threshold() const { return still_threshold_; }
  /// Samples between the end of a motion and the first stance decision at the earliest.
  std::size_t end_of_motion_latency_samples() const { return settings_.window_samples - 1; }

 private:
  void derive_thresholds();
  void adapt_threshold(double statistic, double dt_s);
  void propagate_reference(const ImuSample& s);
  void update_reference(const ImuSample& s, const Vec3& window_mean_f);

  ZeroVelocityGlrtSettings settings_;
  double stance_threshold_ = 0.0;
  double still_threshold_ = 0.0;
  std::vector<ImuSample> ring_;  // W slots, allocated once
  std::size_t next_ = 0;
  std::size_t count_ = 0;
  bool have_last_ = false;
  ImuSample last_{};
  // Rest reference, in the current body frame, and the rotation accumulated since it was taken.
  bool reference_valid_ = false;
  Vec3 f_ref_ = Vec3::Zero();
  std::size_t reference_samples_ = 0;
  double rotation_since_reference_rad_ = 0.0;
  // Distribution of log10 T over the recording (exponential forgetting), fixed size.
  static constexpr int kHistBins = 200;
  static constexpr double kHistLo = -1.0, kHistHi = 9.0;  ///< log10 T range
  /// The histogram's bins divided by hist_scale_ (the forgetting applied since the last
  /// renormalisation), with their sum and first moment: forgetting scales every bin alike, and
  /// Otsu's split does not change under a common scale, so it is applied to the new count only.
  std::array<double, kHistBins> hist_{};
  double hist_scale_ = 1.0, hist_total_ = 0.0, hist_sum_ = 0.0;
  double adapted_threshold_ = 0.0;
};

/// Batch detection over a span with Skog's centred window: the decision for sample k is the
/// streaming detector's for the window k - floor(W/2) .. k - floor(W/2) + W - 1 (shifted
/// inwards at the ends of the span), so a batch and a streaming run agree sample for sample up
/// to that shift. `detector` is copied (its calibration and rest reference are the start state).
std::vector<ZeroVelocityDecision> detect_zero_velocity(std::span<const ImuSample> samples,
                                                       const ZeroVelocityGlrt& detector);
/// Same, with a fresh detector built from the settings (no rest reference until a stance).
std::vector<ZeroVelocityDecision> detect_zero_velocity(std::span<const ImuSample> samples,
                                                       const ZeroVelocityGlrtSettings& settings);

}  // namespace hikz
