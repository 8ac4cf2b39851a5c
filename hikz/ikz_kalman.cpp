#include "hikz/ikz_kalman.h"

#include <Eigen/LU>

namespace hikz {

IkzKalmanFilter::IkzKalmanFilter(const IkzKalmanSettings& s) : s_(s) {
  r_avp_ << s.accel_sigma_mps2 * s.accel_sigma_mps2, s.velocity_sigma_mps * s.velocity_sigma_mps,
      s.position_sigma_m * s.position_sigma_m;
  r_ws_ << s.gyro_sigma_radps * s.gyro_sigma_radps, s.attitude_sigma_rad * s.attitude_sigma_rad;
  reset(Vec15::Zero());
}

void IkzKalmanFilter::reset(const Vec15& z) {
  x_ = z;
  const double p0 = s_.initial_sigma * s_.initial_sigma;
  P_avp_ = Eigen::Matrix3d::Identity() * p0;
  P_ws_ = Eigen::Matrix2d::Identity() * p0;
}

IkzKalmanFilter::Mat15 IkzKalmanFilter::covariance() const {
  Mat15 P = Mat15::Zero();
  const int avp[3] = {kA, kV, kP}, ws[2] = {kOmega, kSigma};
  for (int axis = 0; axis < 3; ++axis) {
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) P(avp[i] + axis, avp[j] + axis) = P_avp_(i, j);
    for (int i = 0; i < 2; ++i)
      for (int j = 0; j < 2; ++j) P(ws[i] + axis, ws[j] + axis) = P_ws_(i, j);
  }
  return P;
}

const IkzKalmanFilter::Vec15& IkzKalmanFilter::step(const Vec15& z, double dt) {
  // Transition F: constant acceleration for [a, v, p], constant rate for [omega, sigma]
  // (eq. 2.84's state matrix), per axis.
  Eigen::Matrix3d F3;
  F3 << 1, 0, 0, dt, 1, 0, 0.5 * dt * dt, dt, 1;
  Eigen::Matrix2d F2;
  F2 << 1, 0, dt, 1;
  // Q: discrete white-jerk / white-angular-acceleration models (Bar-Shalom, 6.2.3).
  const double dt2 = dt * dt, dt3 = dt2 * dt, dt4 = dt3 * dt, dt5 = dt4 * dt;
  const double qj = s_.jerk_psd, qw = s_.angular_accel_psd;
  Eigen::Matrix3d Q3;
  Q3 << dt, dt2 / 2, dt3 / 6, dt2 / 2, dt3 / 3, dt4 / 8, dt3 / 6, dt4 / 8, dt5 / 20;
  Q3 *= qj;
  Eigen::Matrix2d Q2;
  Q2 << dt, dt2 / 2, dt2 / 2, dt3 / 3;
  Q2 *= qw;

  P_avp_ = F3 * P_avp_ * F3.transpose() + Q3;  // eq. 2.85
  P_ws_ = F2 * P_ws_ * F2.transpose() + Q2;
  // eq. 2.86 with H = I: K = P (P + R)^-1
  const Eigen::Matrix3d K3 = P_avp_ * (P_avp_ + Eigen::Matrix3d(r_avp_.asDiagonal())).inverse();
  const Eigen::Matrix2d K2 = P_ws_ * (P_ws_ + Eigen::Matrix2d(r_ws_.asDiagonal())).inverse();
  for (int axis = 0; axis < 3; ++axis) {
    Eigen::Vector3d xa(x_(kA + axis), x_(kV + axis), x_(kP + axis));
    const Eigen::Vector3d za(z(kA + axis), z(kV + axis), z(kP + axis));
    xa = F3 * xa;          // eq. 2.84
    xa += K3 * (za - xa);  // eq. 2.87
    x_(kA + axis) = xa(0);
    x_(kV + axis) = xa(1);
    x_(kP + axis) = xa(2);
    Eigen::Vector2d xw(x_(kOmega + axis), x_(kSigma + axis));
    const Eigen::Vector2d zw(z(kOmega + axis), z(kSigma + axis));
    xw = F2 * xw;
    xw += K2 * (zw - xw);
    x_(kOmega + axis) = xw(0);
    x_(kSigma + axis) = xw(1);
  }
  P_avp_ = (Eigen::Matrix3d::Identity() - K3) * P_avp_;  // eq. 2.88
  P_ws_ = (Eigen::Matrix2d::Identity() - K2) * P_ws_;
  P_avp_ = 0.5 * (P_avp_ + P_avp_.transpose()).eval();
  P_ws_ = 0.5 * (P_ws_ + P_ws_.transpose()).eval();
  return x_;
}

}  // namespace hikz
