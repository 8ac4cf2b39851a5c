#pragma once
// Errors of an MEMS IMU (MPU-9250 class) applied to ideal readings: white noise at the
// datasheet densities, turn-on bias, bias instability (first-order Gauss-Markov), rate/velocity
// random walk of the bias, scale-factor error and cross-axis misalignment; for the magnetometer,
// white noise and hard/soft-iron distortion. Repeatable from a seed.
#include <cstdint>
#include <random>

#include "hikz/types.h"
#include "rig/scenario/imu_error_settings.h"

namespace rig::sim {

using hikz::Mat3;
using hikz::Vec3;

/// The settings are the scenario's (rig/scenario/imu_error_settings.h).
using scenario::ImuErrorSettings;
using scenario::InertialSensorErrors;
using scenario::kBiasReferenceTemperatureC;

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
  Vec3 apply_accel(const Vec3& ideal, double dt_s,
                   double temperature_C = kBiasReferenceTemperatureC);
  Vec3 apply_gyro(const Vec3& ideal, double dt_s,
                  double temperature_C = kBiasReferenceTemperatureC);
  hikz::MagSample apply(const hikz::MagSample& ideal);
  const TriadErrorModel& gyro() const { return gyro_; }
  const TriadErrorModel& accel() const { return accel_; }
  /// The unit's magnetometer: m = soft_iron * m_ideal + hard_iron + noise (stated iron and the
  /// drawn residual together).
  const Mat3& mag_soft_iron() const { return mag_soft_iron_; }
  const Vec3& mag_hard_iron_T() const { return mag_hard_iron_T_; }

 private:
  ImuErrorSettings s_;
  std::mt19937_64 rng_;
  TriadErrorModel gyro_, accel_;
  Mat3 mag_soft_iron_ = Mat3::Identity();
  Vec3 mag_hard_iron_T_ = Vec3::Zero();
  std::normal_distribution<double> n01_{0.0, 1.0};
};

}  // namespace rig::sim
