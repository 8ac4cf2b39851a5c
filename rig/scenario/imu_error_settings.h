#pragma once
// The errors a scenario asks of its simulated MEMS IMU (MPU-9250 class), per triad and for the
// magnetometer: noise densities, biases, scale factors, misalignment, temperature coefficients,
// hard and soft iron, and the seed. rig/sim/imu_error_model.h applies them to ideal readings.
#include <cstdint>

#include "hikz/types.h"

namespace rig::scenario {

struct InertialSensorErrors {
  double noise_density = 0.0;           ///< white noise, unit/sqrt(Hz)
  double turn_on_bias_sigma = 0.0;      ///< per-axis 1-sigma of the constant bias, unit
  double bias_instability_sigma = 0.0;  ///< steady-state 1-sigma of the Gauss-Markov bias, unit
  double bias_correlation_s = 100.0;    ///< Gauss-Markov correlation time, s
  /// Rate random walk, unit/s/sqrt(Hz), in the form hikz::EskfSettings uses: the bias's spread
  /// grows as this * sqrt(t), i.e. this is the square root of the TWO-SIDED PSD of the bias's
  /// derivative, IEEE 952's K, read as the Allan deviation at tau = 3 s (hikz/allan_variance.h).
  double bias_random_walk = 0.0;
  double scale_factor_sigma = 0.0;      ///< per-axis 1-sigma, fraction
  double misalignment_sigma_rad = 0.0;  ///< per-axis-pair 1-sigma cross-axis coupling, rad
  /// Per-axis 1-sigma of the bias's temperature coefficient, unit/degC (drawn once per unit; the
  /// bias moves by coefficient * (T - kBiasReferenceTemperatureC)).
  double bias_temperature_coeff_sigma = 0.0;
};

/// The temperature at which the turn-on bias is the drawn one (the datasheets' 25 degC).
inline constexpr double kBiasReferenceTemperatureC = 25.0;

struct ImuErrorSettings {
  /// MPU-9250 datasheet: gyro rate noise 0.01 deg/s/sqrt(Hz); the constant bias is removed by the
  /// estimators from the rest window, so its size matters little; instability ~0.005 deg/s.
  /// Temperature: the ZRO variation of +-30 deg/s over -40..85 degC (PS-MPU-9250A-01 table 1)
  /// is 0.24 deg/s/degC at most; taken as a 3-sigma bound, 0.08 deg/s/degC.
  InertialSensorErrors gyro{0.01 * 0.017453292519943295,
                            1.0 * 0.017453292519943295,
                            0.005 * 0.017453292519943295,
                            100.0,
                            0.0,
                            0.005,
                            0.002,
                            0.08 * 0.017453292519943295};
  /// MPU-9250 datasheet: accel noise 300 ug/sqrt(Hz); bias: residual after a six-position
  /// calibration (the uncalibrated tolerance is +-60 mg), 3 mg 1-sigma.
  /// Temperature: zero-g change +-1.5 mg/degC (PS-MPU-9250A-01 table 2), as a 3-sigma bound.
  InertialSensorErrors accel{
      300e-6 * 9.80665, 3e-3 * 9.80665, 0.05e-3 * 9.80665, 100.0, 0.0, 0.003, 0.002,
      0.5e-3 * 9.80665};
  double mag_noise_sigma_T = 0.3e-6;  ///< AK8963 white noise per sample (~2 LSB of 0.15 uT)
  /// The iron a scenario states (a uncalibrated part, a calibration test's truth).
  hikz::Vec3 mag_hard_iron_T = hikz::Vec3::Zero();
  hikz::Mat3 mag_soft_iron = hikz::Mat3::Identity();
  /// What a calibration leaves, drawn once per unit (per seed) on top of the stated iron: a
  /// per-axis offset of this 1-sigma, and a symmetric soft-iron matrix I + E with each element of
  /// E of mag_residual_soft_iron_sigma. Together they give each pose its own heading error, which
  /// stays while the pose stays (a white-noise compass has none, and rewards trusting it). The
  /// defaults are a unit after the per-axis max/min calibration of the thesis (its section 2.1.3,
  /// which corrects neither cross-axis soft iron nor the offset's share of an uneven tumble):
  /// 0.4 uT and 1.5 % give a level compass at the thesis's site 1.9 deg RMS of heading error over
  /// units and headings (the cross-axis terms turn the vertical field into a horizontal
  /// offset; tests/rig/mpu9250_model_test.cpp measures it): the thesis's compass-aided HIKZ turned
  /// the real plate 90 deg to 34-36 mrad (Table 4.1), the RepoIMU T-stick's compass errs by 3-7
  /// deg. Zero both for the ideal compass.
  double mag_residual_hard_iron_sigma_T = 0.4e-6;
  double mag_residual_soft_iron_sigma = 0.015;
  std::uint64_t seed = 1;
};

}  // namespace rig::scenario
