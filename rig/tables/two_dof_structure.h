#pragma once
// A two-storey shear frame standing on a moving base (the shaking-table platform).
//
// Relative coordinates z = x - x_b (floor displacement relative to the base):
//   M z'' + C z' + K z = -M 1 a_b,   M = diag(m1, m2),   K = [[k1 + k2, -k2], [-k2, k2]]
// with Rayleigh damping C = alpha M + beta K chosen so that both modes have the damping ratio
// zeta (two modes, two coefficients: alpha = 2 zeta w1 w2 / (w1 + w2), beta = 2 zeta / (w1 + w2)).
// State s = [z1, z2, z1', z2'], s' = A s + B a_b, discretised exactly for a base acceleration
// held constant over each tick: Ad = e^{A dt}, Bd = integral_0^dt e^{A u} du B.
//
// The floors' absolute accelerations are M^-1 (-C z' - K z): they depend on the spring and
// damper forces only, so the top floor (the IMU) is smooth even when the base is jerky.
// The force the base must give the structure is 1^T M x''_abs = -1^T (C z' + K z).
#include <Eigen/Core>
#include <complex>

#include "rig/scenario/scenario.h"

namespace rig::tables {

/// Natural frequencies of the undamped structure, Hz, ascending.
Eigen::Vector2d natural_frequencies_hz(const scenario::StructureSettings& s);

/// Complex ratio of the top floor's absolute displacement to the base displacement in steady
/// state at f_hz (the same model, solved in the frequency domain).
std::complex<double> top_transmissibility(const scenario::StructureSettings& s, double f_hz);

class TwoDofStructure {
 public:
  using Vec4 = Eigen::Matrix<double, 4, 1>;
  using Mat4 = Eigen::Matrix<double, 4, 4>;

  TwoDofStructure(const scenario::StructureSettings& settings, double tick_s);

  /// Advances one tick with the base acceleration held at a_base_mps2 over it.
  void advance(double a_base_mps2);
  /// Starts again at rest (relative displacements and velocities zero).
  void reset() { s_.setZero(); }

  /// Floor displacement relative to the base, m (index 0: first floor, 1: top floor).
  double relative_position_m(int floor) const { return s_(floor); }
  double relative_velocity_mps(int floor) const { return s_(2 + floor); }
  /// Absolute acceleration of a floor, m/s^2 (what an accelerometer on it reads along x).
  double absolute_acceleration_mps2(int floor) const;
  /// Force the base gives the structure, N (the structure pushes the base with minus this).
  double base_force_N() const;

  const Mat4& continuous_a() const { return a_; }
  const Mat4& discrete_a() const { return ad_; }
  double rayleigh_alpha() const { return alpha_; }
  double rayleigh_beta() const { return beta_; }

 private:
  Eigen::Matrix2d m_, c_, k_;
  Mat4 a_, ad_;
  Vec4 b_, bd_;
  Vec4 s_ = Vec4::Zero();
  double alpha_ = 0.0, beta_ = 0.0;
};

}  // namespace rig::tables
