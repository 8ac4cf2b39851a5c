#pragma once
// The thesis's family of pipelines in one mechanism: strapdown (2.56-2.70), IKZ (+ 15-state KF,
// ZUPT, ZARUT), IKZ/CF (+ complementary filter with gravity-derived initial attitude) and HIKZ
// (+ gravity filter, magnetometer hard/soft iron, Chebyshev low-pass, tilt-compensated heading
// with declination, yaw correction, ZVOB), as fig. 3.1 / section 3.3. Each pipeline is a preset of
// ThesisPipelineSettings, so the differences between them are visible in one struct.
#include <string>

#include "hikz/chebyshev.h"
#include "hikz/complementary_filter.h"
#include "hikz/estimator.h"
#include "hikz/first_order_filter.h"
#include "hikz/iir_filter.h"
#include "hikz/ikz_kalman.h"
#include "hikz/yaw_correction.h"
#include "hikz/zero_velocity.h"

namespace hikz {

enum class ZeroVelocityRule {
  kNone,  ///< no zero-velocity update
  kZupt,  ///< IKZ: band-pass threshold on |a_n| (2.89-2.93)
  kZvob,  ///< HIKZ: per-axis zeta from the run's rest window (3.1-3.3)
};

/// How the attitude integrator (2.56-2.57, 2.68) advances sigma_n each sample.
enum class AttitudeIntegration {
  /// The body rates turn the attitude itself (q <- q Exp(omega_b dt), thesis 2.41-2.48), and
  /// sigma_n is read back from it, continuous with the previous sample. Equal to the Euler-rate
  /// rectangle rule to first order in dt, and without its singularity: near pitch +-90 deg
  /// 2.57's tan and 1/cos of pitch amplify any offset the Kalman filter leaves in sigma_n (it is
  /// fed back as the next sample's start), which is how `ikz` reached 30.7 deg RMS on RepoIMU
  /// T-stick 11/2 (docs/real-data.md). Default (docs/deviations.md).
  kRotation,
  /// sigma_n += J(sigma_n) omega_b dt: 2.57 integrated by the rectangle rule, as printed.
  kEulerRates,
};

/// The rotation term subtracted in eq. 2.64.
enum class InertialTerm {
  /// 2 Omega_ie x v (Coriolis of the local-level frame), expressed in b: the physics of a
  /// velocity integrated in n. Default (docs/deviations.md).
  kCoriolis,
  /// (omega + Omega) x v_b as printed in 2.64: the transport term of a body-frame velocity,
  /// which is wrong for a velocity integrated in n; kept to measure its effect.
  kAsPrinted,
};

struct ThesisPipelineSettings {
  std::string name = "strapdown";
  /// Subtract the mean gyro reading of the rest window (the thesis is silent; every MPU-9250
  /// driver does it at start-up, and a +-5 deg/s turn-on offset would swamp everything).
  bool subtract_rest_gyro_bias = true;
  bool zarut = false;
  ZeroVelocityRule zero_velocity = ZeroVelocityRule::kNone;
  bool kalman = false;
  bool complementary = false;
  bool gravity_filter = false;
  bool magnetometer = false;  ///< Chebyshev low-pass + H_c + yaw correction (HIKZ)
  InertialTerm inertial_term = InertialTerm::kCoriolis;
  AttitudeIntegration attitude_integration = AttitudeIntegration::kRotation;

  BandPassRestSettings zupt{};
  BandPassRestSettings zarut_detector{};
  IkzKalmanSettings kalman_settings{};
  ComplementarySettings cf{};
  /// Lambda of the gravity filter (2.72); 0.999 at 500 Hz is a 2 s time constant, long against a
  /// table move so that the move's acceleration barely enters |g_f|.
  double gravity_lambda = 0.999;
  /// Magnetometer low-pass: the thesis says 3rd order (and 5th in one place); type I.
  ChebyshevSettings mag_filter{3, 1.0, 5.0, 100.0, FilterBand::kLowPass};
  /// Hard/soft-iron calibration applied before the filter: m_c = soft_iron * (m - offset).
  Vec3 mag_offset_T = Vec3::Zero();
  Mat3 mag_soft_iron = Mat3::Identity();
  /// Reject a magnetometer sample whose magnitude differs from the WMM field by more than this
  /// fraction (0 = never; the thesis rejects nothing).
  double mag_reject_fraction = 0.0;
  YawCorrectionSettings yaw{};

  static ThesisPipelineSettings strapdown();
  static ThesisPipelineSettings ikz();
  static ThesisPipelineSettings ikz_cf();
  static ThesisPipelineSettings hikz();
};

class ThesisPipeline final : public Estimator {
 public:
  explicit ThesisPipeline(ThesisPipelineSettings s);
  std::string_view name() const override { return s_.name; }
  const ThesisPipelineSettings& settings() const { return s_; }
  const ZvobThreshold& zvob() const { return zvob_; }
  const Vec3& gyro_bias() const { return gyro_bias_; }
  double yaw_threshold() const { return yaw_.threshold(); }

 protected:
  void on_initialise(const RestWindow& rest) override;
  Estimate on_imu(const ImuSample& s, double dt_s) override;
  bool on_mag(const MagSample& s) override;
  bool uses_magnetometer() const override { return s_.magnetometer; }

 private:
  Vec3 gravity_free_acceleration_n(const Vec3& f_b, const Mat3& C_nb, double g) const;
  double gravity_magnitude() const;

  ThesisPipelineSettings s_;
  Vec3 gyro_bias_ = Vec3::Zero();
  Vec3 rpy_ = Vec3::Zero();  ///< integrator state sigma_n; yaw kept continuous (unwrapped)
  Vec3 v_n_ = Vec3::Zero();
  Vec3 p_n_ = Vec3::Zero();
  Vec3 tilt_ref_ = Vec3::Zero();
  BandPassRestDetector zupt_, zarut_;
  ZvobThreshold zvob_{};
  IkzKalmanFilter kf_;
  GravityFilter gravity_;
  IirFilter mag_filter_[3];
  Vec3 m_f_b_ = Vec3::Zero();
  Vec3 last_omega_b_ = Vec3::Zero();
  bool have_mag_ = false;
  YawCorrection yaw_;
};

}  // namespace hikz
