#pragma once
// Errors of an MEMS IMU (MPU-9250 class) applied to ideal readings: white noise at the
// datasheet densities, turn-on bias, bias instability (first-order Gauss-Markov), rate/velocity
// random walk of the bias, scale-factor error and cross-axis misalignment; for the magnetometer,
// white noise and hard/soft-iron distortion. Repeatable from a seed.
#include <cstdint>
#include <random>

#include "hikz/types.h"

namespace rig::sim {

using hikz::Mat3;
using hikz::Vec3;

struct InertialSensorErrors {
  double noise_density = 0.0;          ///< white noise, unit/sqrt(Hz)
  double turn_on_bias_sigma = 0.0;     ///< per-axis 1-sigma of the constant bias, unit
  double bias_instability_sigma = 0.0; ///< steady-state 1-sigma of the Gauss-Markov bias, unit
  double bias_correlation_s = 100.0;   ///< Gauss-Markov correlation time, s
  /// Rate random walk, unit/s/sqrt(Hz), in the form hikz::EskfSettings uses: the bias's spread
  /// grows as this * sqrt(t), i.e. this is the square root of the TWO-SIDED PSD of the bias's
  /// derivative, IEEE 952's K, read as the Allan deviation at tau = 3 s (hikz/allan_variance.h).
  double bias_random_walk = 0.0;
  double scale_factor_sigma = 0.0;     ///< per-axis 1-sigma, fraction
  double misalignment_sigma_rad = 0.0; ///< per-axis-pair 1-sigma cross-axis coupling, rad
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
  InertialSensorErrors gyro{0.01 * 0.017453292519943295, 1.0 * 0.017453292519943295,
                            0.005 * 0.017453292519943295, 100.0, 0.0, 0.005, 0.002,
                            0.08 * 0.017453292519943295};
  /// MPU-9250 datasheet: accel noise 300 ug/sqrt(Hz); bias: residual after a six-position
  /// calibration (the uncalibrated tolerance is +-60 mg), 3 mg 1-sigma.
  /// Temperature: zero-g change +-1.5 mg/degC (PS-MPU-9250A-01 table 2), as a 3-sigma bound.
  InertialSensorErrors accel{300e-6 * 9.80665, 3e-3 * 9.80665, 0.05e-3 * 9.80665, 100.0, 0.0, 0.003,
                             0.002, 0.5e-3 * 9.80665};
  double mag_noise_sigma_T = 0.3e-6;  ///< AK8963 white noise per sample (~2 LSB of 0.15 uT)
  Vec3 mag_hard_iron_T = Vec3::Zero();
  Mat3 mag_soft_iron = Mat3::Identity();
  std::uint64_t seed = 1;
};

/// One sensor triad's error state.
class TriadErrorModel {
 public:
  TriadErrorModel(const InertialSensorErrors& e, std::mt19937_64& rng);
  /// Applies the errors to an ideal reading over one sample period dt_s, at temperature_C.
  Vec3 apply(const Vec3& ideal, double dt_s, std::mt19937_64& rng,
             double temperature_C = kBiasReferenceTemperatureC);
  /// The constant (turn-on) bias at the reference temperature.
  const Vec3& bias() const { return bias_; }
  /// The gain matrix the ideal reading is multiplied by: (I + scale factors) * misalignment.
  const Mat3& gain() const { return M_; }
  /// The Gauss-Markov part of the bias now (bias instability), unit.
  const Vec3& bias_instability_state() const { return gm_; }
  /// The bias's temperature coefficients, unit/degC per axis.
  const Vec3& bias_temperature_coeff() const { return temp_coeff_; }

 private:
  InertialSensorErrors e_;
  Mat3 M_ = Mat3::Identity();  ///< (I + scale) * misalignment
  Vec3 bias_ = Vec3::Zero(), gm_ = Vec3::Zero(), rw_ = Vec3::Zero(), temp_coeff_ = Vec3::Zero();
  std::normal_distribution<double> n01_{0.0, 1.0};
};

class ImuErrorModel {
 public:
  explicit ImuErrorModel(const ImuErrorSettings& s = {});
  hikz::ImuSample apply(const hikz::ImuSample& ideal, double dt_s,
                        double temperature_C = kBiasReferenceTemperatureC);
  /// One triad alone, for a chip whose accelerometer and gyroscope sample at different rates.
  Vec3 apply_accel(const Vec3& ideal, double dt_s, double temperature_C = kBiasReferenceTemperatureC);
  Vec3 apply_gyro(const Vec3& ideal, double dt_s, double temperature_C = kBiasReferenceTemperatureC);
  hikz::MagSample apply(const hikz::MagSample& ideal);
  const TriadErrorModel& gyro() const { return gyro_; }
  const TriadErrorModel& accel() const { return accel_; }

 private:
  ImuErrorSettings s_;
  std::mt19937_64 rng_;
  TriadErrorModel gyro_, accel_;
  std::normal_distribution<double> n01_{0.0, 1.0};
};

}  // namespace rig::sim
