#include "hikz/ikz_kalman.h"

#include <Eigen/Cholesky>

namespace hikz {

IkzKalmanFilter::IkzKalmanFilter(const IkzKalmanSettings& s) : s_(s) {
  Vec15 r;
  r.segment<3>(kA).setConstant(s.accel_sigma_mps2 * s.accel_sigma_mps2);
  r.segment<3>(kV).setConstant(s.velocity_sigma_mps * s.velocity_sigma_mps);
  r.segment<3>(kP).setConstant(s.position_sigma_m * s.position_sigma_m);
  r.segment<3>(kOmega).setConstant(s.gyro_sigma_radps * s.gyro_sigma_radps);
  r.segment<3>(kSigma).setConstant(s.attitude_sigma_rad * s.attitude_sigma_rad);
  R_ = r.asDiagonal();
  reset(Vec15::Zero());
}

void IkzKalmanFilter::reset(const Vec15& z) {
  x_ = z;
  P_ = Mat15::Identity() * (s_.initial_sigma * s_.initial_sigma);
}

const IkzKalmanFilter::Vec15& IkzKalmanFilter::step(const Vec15& z, double dt) {
  // Transition F: constant acceleration for [a, v, p], constant rate for [omega, sigma].
  Mat15 F = Mat15::Identity();
  const Mat3 I = Mat3::Identity();
  F.block<3, 3>(kV, kA) = I * dt;
  F.block<3, 3>(kP, kV) = I * dt;
  F.block<3, 3>(kP, kA) = I * (0.5 * dt * dt);
  F.block<3, 3>(kSigma, kOmega) = I * dt;
  // Q: discrete white-jerk / white-angular-acceleration models (Bar-Shalom, 6.2.3).
  Mat15 Q = Mat15::Zero();
  const double dt2 = dt * dt, dt3 = dt2 * dt, dt4 = dt3 * dt, dt5 = dt4 * dt;
  const double qj = s_.jerk_psd;
  Q.block<3, 3>(kA, kA) = I * (qj * dt);
  Q.block<3, 3>(kA, kV) = Q.block<3, 3>(kV, kA) = I * (qj * dt2 / 2.0);
  Q.block<3, 3>(kA, kP) = Q.block<3, 3>(kP, kA) = I * (qj * dt3 / 6.0);
  Q.block<3, 3>(kV, kV) = I * (qj * dt3 / 3.0);
  Q.block<3, 3>(kV, kP) = Q.block<3, 3>(kP, kV) = I * (qj * dt4 / 8.0);
  Q.block<3, 3>(kP, kP) = I * (qj * dt5 / 20.0);
  const double qw = s_.angular_accel_psd;
  Q.block<3, 3>(kOmega, kOmega) = I * (qw * dt);
  Q.block<3, 3>(kOmega, kSigma) = Q.block<3, 3>(kSigma, kOmega) = I * (qw * dt2 / 2.0);
  Q.block<3, 3>(kSigma, kSigma) = I * (qw * dt3 / 3.0);

  x_ = F * x_;                          // eq. 2.84
  P_ = F * P_ * F.transpose() + Q;      // eq. 2.85
  const Mat15 S = P_ + R_;              // H = I
  const Mat15 K = S.llt().solve(P_).transpose();  // eq. 2.86: K = P S^-1 (S, P symmetric)
  x_ += K * (z - x_);                   // eq. 2.87
  P_ = (Mat15::Identity() - K) * P_;    // eq. 2.88
  P_ = 0.5 * (P_ + P_.transpose());
  return x_;
}

}  // namespace hikz
