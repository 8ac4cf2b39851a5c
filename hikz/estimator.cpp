#include "hikz/estimator.h"

#include <cmath>
#include <numeric>

namespace hikz {

void Estimator::initialise(const NavigationContext& ctx, const RestWindow& rest) {
  if (rest.imu.size() < 2) {
    throw EstimatorError(std::string(name()) +
                         ": the rest window holds fewer than 2 IMU samples; the thresholds "
                         "derived from rest (ZVOB zeta, yaw threshold, initial attitude, gyro "
                         "bias) cannot be computed");
  }
  for (const auto& s : rest.imu) {
    if (!std::isfinite(s.t_s) || !all_finite(s.specific_force_b) || !all_finite(s.omega_b)) {
      throw EstimatorError(std::string(name()) + ": the rest window contains a non-finite sample");
    }
  }
  const double span = rest.imu.back().t_s - rest.imu.front().t_s;
  if (!(span > 0.0))
    throw EstimatorError(std::string(name()) + ": rest window time does not increase");
  ctx_ = ctx;
  nominal_dt_s_ = span / static_cast<double>(rest.imu.size() - 1);
  on_initialise(rest);
  initialised_ = true;
}

Estimate Estimator::add_imu(const ImuSample& s) {
  if (!initialised_) throw EstimatorError(std::string(name()) + ": add_imu before initialise");
  const bool finite =
      std::isfinite(s.t_s) && all_finite(s.specific_force_b) && all_finite(s.omega_b);
  const bool forward = std::isnan(last_imu_t_) || (finite && s.t_s > last_imu_t_);
  if (!finite || !forward) {
    ++rejected_imu_;
    Estimate e = last_;
    e.flags |= kFlagInvalidInput;
    return e;
  }
  double dt = std::isnan(last_imu_t_) ? nominal_dt_s_ : s.t_s - last_imu_t_;
  std::uint32_t flags = kFlagNone;
  if (dt > gate.gap_factor * nominal_dt_s_) flags |= kFlagTimeGap;
  if (std::isnan(first_imu_t_)) first_imu_t_ = s.t_s;
  last_imu_t_ = s.t_s;

  Estimate e = on_imu(s, dt);
  if (mag_rejected_pending_) {
    flags |= kFlagMagRejected;
    mag_rejected_pending_ = false;
  }
  if (uses_magnetometer()) {
    const double since = std::isnan(last_mag_t_) ? s.t_s - first_imu_t_ : s.t_s - last_mag_t_;
    if (std::isnan(last_mag_t_) || since > gate.mag_timeout_s) flags |= kFlagNoMagnetometer;
  }
  e.flags |= flags;
  last_ = e;
  return e;
}

void Estimator::add_mag(const MagSample& s) {
  if (!initialised_) throw EstimatorError(std::string(name()) + ": add_mag before initialise");
  const bool finite = std::isfinite(s.t_s) && all_finite(s.m_b);
  const bool forward = std::isnan(last_mag_t_) || (finite && s.t_s > last_mag_t_);
  if (!finite || !forward) {
    ++rejected_mag_;
    mag_rejected_pending_ = true;
    return;
  }
  last_mag_t_ = s.t_s;
  if (!on_mag(s)) mag_rejected_pending_ = true;
}

}  // namespace hikz
