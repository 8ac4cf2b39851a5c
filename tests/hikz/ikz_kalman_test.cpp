#include "hikz/ikz_kalman.h"

#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <random>

using namespace hikz;
using Vec15 = IkzKalmanFilter::Vec15;
using Mat15 = IkzKalmanFilter::Mat15;

namespace {
// The dense 15-state filter of eqs. 2.84-2.88 written out directly: the oracle for the
// per-axis implementation.
struct DenseIkz {
  IkzKalmanSettings s;
  Vec15 x = Vec15::Zero();
  Mat15 P = Mat15::Identity();
  Mat15 R = Mat15::Zero();
  explicit DenseIkz(const IkzKalmanSettings& st) : s(st) {
    Vec15 r;
    r.segment<3>(0).setConstant(s.accel_sigma_mps2 * s.accel_sigma_mps2);
    r.segment<3>(3).setConstant(s.velocity_sigma_mps * s.velocity_sigma_mps);
    r.segment<3>(6).setConstant(s.position_sigma_m * s.position_sigma_m);
    r.segment<3>(9).setConstant(s.gyro_sigma_radps * s.gyro_sigma_radps);
    r.segment<3>(12).setConstant(s.attitude_sigma_rad * s.attitude_sigma_rad);
    R = r.asDiagonal();
    P *= s.initial_sigma * s.initial_sigma;
  }
  void step(const Vec15& z, double dt) {
    Mat15 F = Mat15::Identity();
    const Mat3 I = Mat3::Identity();
    F.block<3, 3>(3, 0) = I * dt;
    F.block<3, 3>(6, 3) = I * dt;
    F.block<3, 3>(6, 0) = I * (0.5 * dt * dt);
    F.block<3, 3>(12, 9) = I * dt;
    Mat15 Q = Mat15::Zero();
    const double q = s.jerk_psd, w = s.angular_accel_psd;
    const double d2 = dt * dt, d3 = d2 * dt, d4 = d3 * dt, d5 = d4 * dt;
    Q.block<3, 3>(0, 0) = I * q * dt;
    Q.block<3, 3>(0, 3) = Q.block<3, 3>(3, 0) = I * q * d2 / 2;
    Q.block<3, 3>(0, 6) = Q.block<3, 3>(6, 0) = I * q * d3 / 6;
    Q.block<3, 3>(3, 3) = I * q * d3 / 3;
    Q.block<3, 3>(3, 6) = Q.block<3, 3>(6, 3) = I * q * d4 / 8;
    Q.block<3, 3>(6, 6) = I * q * d5 / 20;
    Q.block<3, 3>(9, 9) = I * w * dt;
    Q.block<3, 3>(9, 12) = Q.block<3, 3>(12, 9) = I * w * d2 / 2;
    Q.block<3, 3>(12, 12) = I * w * d3 / 3;
    x = F * x;
    P = F * P * F.transpose() + Q;
    const Mat15 K = (P + R).llt().solve(P).transpose();
    x += K * (z - x);
    P = (Mat15::Identity() - K) * P;
  }
};
}  // namespace

TEST(IkzKalman, PerAxisFilterEqualsTheDense15StateFilter) {
  // GIVEN the same settings and the same random measurements
  IkzKalmanSettings s;
  IkzKalmanFilter f(s);
  DenseIkz d(s);
  std::mt19937_64 rng(11);
  std::normal_distribution<double> n(0.0, 1.0);
  for (int k = 0; k < 2000; ++k) {
    Vec15 z;
    for (int i = 0; i < 15; ++i) z(i) = n(rng) * 0.1 + 0.01 * k * (i % 4);
    const double dt = 0.002 * (1.0 + 0.1 * std::sin(k));  // uneven steps
    f.step(z, dt);
    d.step(z, dt);
  }
  // THEN states and covariances agree to round-off
  EXPECT_LT((f.state() - d.x).norm(), 1e-9 * (1.0 + d.x.norm()));
  EXPECT_LT((f.covariance() - d.P).norm(), 1e-12);
}
