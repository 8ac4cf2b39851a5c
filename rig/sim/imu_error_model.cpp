#include "rig/sim/imu_error_model.h"

#include <cmath>

#include "hikz/imu_noise.h"

namespace rig::sim {

TriadErrorModel::TriadErrorModel(const InertialSensorErrors& e, std::mt19937_64& rng) : e_(e) {
  Mat3 scale = Mat3::Identity(), mis = Mat3::Identity();
  for (int i = 0; i < 3; ++i) {
    scale(i, i) += e.scale_factor_sigma * n01_(rng);
    bias_(i) = e.turn_on_bias_sigma * n01_(rng);
    gm_(i) = e.bias_instability_sigma * n01_(rng);  // start in the stationary distribution
    for (int j = 0; j < 3; ++j)
      if (i != j) mis(i, j) = e.misalignment_sigma_rad * n01_(rng);
  }
  M_ = scale * mis;
  // Drawn whatever the sigma, so that a seed's other figures do not depend on it.
  for (int i = 0; i < 3; ++i) temp_coeff_(i) = e.bias_temperature_coeff_sigma * n01_(rng);
}

Vec3 TriadErrorModel::apply(const Vec3& ideal, double dt, std::mt19937_64& rng,
                            double temperature_C) {
  // Exact discretisation of the Gauss-Markov process: x' = phi x + sigma sqrt(1 - phi^2) w.
  const double phi = std::exp(-dt / e_.bias_correlation_s);
  const double gm_drive = e_.bias_instability_sigma * std::sqrt(1.0 - phi * phi);
  // The datasheet density is one-sided: each sample of noise filling the Nyquist band has
  // sigma = N sqrt(f_s / 2) (hikz/imu_noise.h), and the Allan deviation is N / sqrt(2 tau).
  const double white = hikz::per_sample_sigma(e_.noise_density, 1.0 / dt);
  Vec3 out;
  for (int i = 0; i < 3; ++i) {
    gm_(i) = phi * gm_(i) + gm_drive * n01_(rng);
    rw_(i) += e_.bias_random_walk * std::sqrt(dt) * n01_(rng);
  }
  out = M_ * ideal + bias_ + gm_ + rw_ + temp_coeff_ * (temperature_C - kBiasReferenceTemperatureC);
  for (int i = 0; i < 3; ++i) out(i) += white * n01_(rng);
  return out;
}

ImuErrorModel::ImuErrorModel(const ImuErrorSettings& s)
    : s_(s), rng_(s.seed), gyro_(s.gyro, rng_), accel_(s.accel, rng_) {
  // The magnetometer's residual iron comes from a stream of its own (the seed through a fixed
  // mix), drawn whatever the sigmas, so that no other reading of a seed depends on it.
  std::mt19937_64 unit(s.seed ^ 0x6d61672d69726f6eULL);  // "mag-iron"
  std::normal_distribution<double> n01(0.0, 1.0);
  Vec3 offset;
  for (int i = 0; i < 3; ++i) offset(i) = s.mag_residual_hard_iron_sigma_T * n01(unit);
  Mat3 e = Mat3::Zero();
  for (int i = 0; i < 3; ++i) {
    for (int j = i; j < 3; ++j) {
      e(i, j) = e(j, i) = s.mag_residual_soft_iron_sigma * n01(unit);
    }
  }
  // The residual acts on what the stated iron delivers, as a calibration's leftovers do.
  mag_soft_iron_ = (Mat3::Identity() + e) * s.mag_soft_iron;
  mag_hard_iron_T_ = (Mat3::Identity() + e) * s.mag_hard_iron_T + offset;
}

hikz::ImuSample ImuErrorModel::apply(const hikz::ImuSample& ideal, double dt,
                                     double temperature_C) {
  hikz::ImuSample out = ideal;
  out.specific_force_b = accel_.apply(ideal.specific_force_b, dt, rng_, temperature_C);
  out.omega_b = gyro_.apply(ideal.omega_b, dt, rng_, temperature_C);
  return out;
}

Vec3 ImuErrorModel::apply_accel(const Vec3& ideal, double dt, double temperature_C) {
  return accel_.apply(ideal, dt, rng_, temperature_C);
}

Vec3 ImuErrorModel::apply_gyro(const Vec3& ideal, double dt, double temperature_C) {
  return gyro_.apply(ideal, dt, rng_, temperature_C);
}

hikz::MagSample ImuErrorModel::apply(const hikz::MagSample& ideal) {
  hikz::MagSample out = ideal;
  out.m_b = mag_soft_iron_ * ideal.m_b + mag_hard_iron_T_;
  for (int i = 0; i < 3; ++i) out.m_b(i) += s_.mag_noise_sigma_T * n01_(rng_);
  return out;
}

}  // namespace rig::sim
