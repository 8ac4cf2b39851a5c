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
    : s_(s), rng_(s.seed), gyro_(s.gyro, rng_), accel_(s.accel, rng_) {}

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
  out.m_b = s_.mag_soft_iron * ideal.m_b + s_.mag_hard_iron_T;
  for (int i = 0; i < 3; ++i) out.m_b(i) += s_.mag_noise_sigma_T * n01_(rng_);
  return out;
}

}  // namespace rig::sim
