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
  double bias_random_walk = 0.0;       ///< unit/s/sqrt(Hz) (rate random walk)
  double scale_factor_sigma = 0.0;     ///< per-axis 1-sigma, fraction
  double misalignment_sigma_rad = 0.0; ///< per-axis-pair 1-sigma cross-axis coupling, rad
};

struct ImuErrorSettings {
  /// MPU-9250 datasheet: gyro rate noise 0.01 deg/s/sqrt(Hz); the constant bias is removed by the
  /// estimators from the rest window, so its size matters little; instability ~0.005 deg/s.
  InertialSensorErrors gyro{0.01 * 0.017453292519943295, 1.0 * 0.017453292519943295,
                            0.005 * 0.017453292519943295, 100.0, 0.0, 0.005, 0.002};
  /// MPU-9250 datasheet: accel noise 300 ug/sqrt(Hz); bias: residual after a six-position
  /// calibration (the uncalibrated tolerance is +-60 mg), 3 mg 1-sigma.
  InertialSensorErrors accel{300e-6 * 9.80665, 3e-3 * 9.80665, 0.05e-3 * 9.80665, 100.0, 0.0, 0.003,
                             0.002};
  double mag_noise_sigma_T = 0.3e-6;  ///< AK8963 white noise per sample (~2 LSB of 0.15 uT)
  Vec3 mag_hard_iron_T = Vec3::Zero();
  Mat3 mag_soft_iron = Mat3::Identity();
  std::uint64_t seed = 1;
};

/// One sensor triad's error state.
class TriadErrorModel {
 public:
  TriadErrorModel(const InertialSensorErrors& e, std::mt19937_64& rng);
  /// Applies the errors to an ideal reading over one sample period dt_s.
  Vec3 apply(const Vec3& ideal, double dt_s, std::mt19937_64& rng);
  const Vec3& bias() const { return bias_; }

 private:
  InertialSensorErrors e_;
  Mat3 M_ = Mat3::Identity();  ///< (I + scale) * misalignment
  Vec3 bias_ = Vec3::Zero(), gm_ = Vec3::Zero(), rw_ = Vec3::Zero();
  std::normal_distribution<double> n01_{0.0, 1.0};
};

class ImuErrorModel {
 public:
  explicit ImuErrorModel(const ImuErrorSettings& s = {});
  hikz::ImuSample apply(const hikz::ImuSample& ideal, double dt_s);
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
