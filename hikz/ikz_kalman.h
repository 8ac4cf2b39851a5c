#pragma once
// The IKZ linear Kalman filter: 15 states x = [a_n, v_n, p_n, omega_n, sigma_n] (IKZ/CF paper
// eqs. 9-15; thesis 2.83-2.88 lists the v, p, sigma part). The measurement is the same 15
// quantities from the integrators (H = I); the filtered state is fed back as the previous sample
// of the integrators. It is a smoother on integrator outputs, not an error-state filter: kept
// faithful on purpose, so that its weakness shows in the scores.
#include <Eigen/Core>

#include "hikz/types.h"

namespace hikz {

struct IkzKalmanSettings {
  /// Process noise: white jerk spectral density for the [a, v, p] chain, (m/s^3)^2/Hz. A table
  /// move of 0.2 m in ~2 s has jerks of a few m/s^3.
  double jerk_psd = 25.0;
  /// Process noise: white angular acceleration density for [omega, sigma], (rad/s^2)^2/Hz.
  double angular_accel_psd = 25.0;
  /// Measurement noise of a_n: accelerometer density (MPU-9250: 300 ug/sqrt(Hz)) times
  /// sqrt(bandwidth), as a standard deviation, m/s^2.
  double accel_sigma_mps2 = 300e-6 * 9.80665 * 10.0;
  /// Measurement noise of omega_n: gyro density (0.01 deg/s/sqrt(Hz)) times sqrt(bandwidth), rad/s.
  double gyro_sigma_radps = 0.01 * 0.017453292519943295 * 10.0;
  /// Measurement noise of the integrated v, p, sigma: the integrators carry the same noise
  /// integrated over one step; small values make the filter follow its measurement closely.
  double velocity_sigma_mps = 1e-3;
  double position_sigma_m = 1e-4;
  double attitude_sigma_rad = 1e-3;
  double initial_sigma = 1e-3;  ///< initial standard deviation of every state
};

/// With H = I, a diagonal R and the same noise on every axis, the 15 states split exactly into
/// three identical [a, v, p] chains and three identical [omega, sigma] chains that share one
/// covariance each: the filter runs one 3x3 and one 2x2 covariance and applies their gains to
/// every axis, which is the 15-state filter's arithmetic without its zeros (the equivalence is
/// tested against the dense 15-state form in tests/hikz/ikz_kalman_test.cpp).
class IkzKalmanFilter {
 public:
  using Vec15 = Eigen::Matrix<double, 15, 1>;
  using Mat15 = Eigen::Matrix<double, 15, 15>;
  enum Block { kA = 0, kV = 3, kP = 6, kOmega = 9, kSigma = 12 };

  explicit IkzKalmanFilter(const IkzKalmanSettings& s = {});
  /// Sets x to z and P to the initial covariance.
  void reset(const Vec15& z);
  /// One prediction (2.84-2.85) over dt_s and one update with z (2.86-2.88). Returns x.
  const Vec15& step(const Vec15& z, double dt_s);
  const Vec15& state() const { return x_; }
  /// The full 15x15 covariance (assembled from the per-axis blocks).
  Mat15 covariance() const;

 private:
  IkzKalmanSettings s_;
  Vec15 x_ = Vec15::Zero();
  Eigen::Matrix3d P_avp_ = Eigen::Matrix3d::Identity();  ///< [a, v, p] of one axis
  Eigen::Matrix2d P_ws_ = Eigen::Matrix2d::Identity();   ///< [omega, sigma] of one axis
  Eigen::Vector3d r_avp_ = Eigen::Vector3d::Ones();
  Eigen::Vector2d r_ws_ = Eigen::Vector2d::Ones();
};

}  // namespace hikz
