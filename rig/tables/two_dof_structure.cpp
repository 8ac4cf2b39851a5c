#include "rig/tables/two_dof_structure.h"

#include <Eigen/Dense>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <unsupported/Eigen/MatrixFunctions>

namespace rig::tables {
namespace {
constexpr double kTwoPi = 2.0 * std::numbers::pi;

void check(const scenario::StructureSettings& s) {
  if (!(s.m1_kg > 0.0 && s.m2_kg > 0.0 && s.k1_Npm > 0.0 && s.k2_Npm > 0.0 && s.zeta >= 0.0))
    throw std::invalid_argument("TwoDofStructure: masses and stiffnesses must be > 0, zeta >= 0");
}

Eigen::Matrix2d mass(const scenario::StructureSettings& s) {
  return Eigen::Vector2d(s.m1_kg, s.m2_kg).asDiagonal();
}

Eigen::Matrix2d stiffness(const scenario::StructureSettings& s) {
  Eigen::Matrix2d k;
  k << s.k1_Npm + s.k2_Npm, -s.k2_Npm, -s.k2_Npm, s.k2_Npm;
  return k;
}

// Rayleigh coefficients giving both modes the ratio zeta: zeta_i = alpha / (2 w_i) + beta w_i / 2.
Eigen::Vector2d rayleigh(const scenario::StructureSettings& s) {
  const Eigen::Vector2d w = kTwoPi * natural_frequencies_hz(s);
  return {2.0 * s.zeta * w(0) * w(1) / (w(0) + w(1)), 2.0 * s.zeta / (w(0) + w(1))};
}
}  // namespace

Eigen::Vector2d natural_frequencies_hz(const scenario::StructureSettings& s) {
  check(s);
  // Generalised symmetric eigenproblem K phi = w^2 M phi.
  Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::Matrix2d> es(stiffness(s), mass(s));
  return es.eigenvalues().cwiseSqrt() / kTwoPi;
}

std::complex<double> top_transmissibility(const scenario::StructureSettings& s, double f_hz) {
  const Eigen::Vector2d ab = rayleigh(s);
  const Eigen::Matrix2d m = mass(s), k = stiffness(s), c = ab(0) * m + ab(1) * k;
  const double w = kTwoPi * f_hz;
  using Mat2c = Eigen::Matrix2cd;
  const std::complex<double> iw(0.0, w);
  // Base displacement 1: base acceleration -w^2, so (K + iw C - w^2 M) Z = w^2 M 1.
  const Mat2c d = k.cast<std::complex<double>>() + iw * c.cast<std::complex<double>>() -
                  (w * w) * m.cast<std::complex<double>>();
  const Eigen::Vector2cd rhs = (w * w) * (m * Eigen::Vector2d::Ones()).cast<std::complex<double>>();
  const Eigen::Vector2cd z = d.partialPivLu().solve(rhs);
  return 1.0 + z(1);
}

TwoDofStructure::TwoDofStructure(const scenario::StructureSettings& settings, double tick_s) {
  check(settings);
  if (!(tick_s > 0.0)) throw std::invalid_argument("TwoDofStructure: tick must be > 0");
  const Eigen::Vector2d ab = rayleigh(settings);
  alpha_ = ab(0);
  beta_ = ab(1);
  m_ = mass(settings);
  k_ = stiffness(settings);
  c_ = alpha_ * m_ + beta_ * k_;
  const Eigen::Matrix2d m_inv = m_.inverse();
  a_.setZero();
  a_.topRightCorner<2, 2>().setIdentity();
  a_.bottomLeftCorner<2, 2>() = -m_inv * k_;
  a_.bottomRightCorner<2, 2>() = -m_inv * c_;
  b_ << 0.0, 0.0, -1.0, -1.0;  // -M^-1 M 1
  // Van Loan: exp([[A, B], [0, 0]] dt) = [[Ad, Bd], [0, 1]].
  Eigen::Matrix<double, 5, 5> aug = Eigen::Matrix<double, 5, 5>::Zero();
  aug.topLeftCorner<4, 4>() = a_ * tick_s;
  aug.topRightCorner<4, 1>() = b_ * tick_s;
  const Eigen::Matrix<double, 5, 5> e = aug.exp();
  ad_ = e.topLeftCorner<4, 4>();
  bd_ = e.topRightCorner<4, 1>();
}

void TwoDofStructure::advance(double a_base_mps2) { s_ = ad_ * s_ + bd_ * a_base_mps2; }

double TwoDofStructure::absolute_acceleration_mps2(int floor) const {
  const Eigen::Vector2d f = -(c_ * s_.tail<2>() + k_ * s_.head<2>());
  return f(floor) / m_(floor, floor);
}

double TwoDofStructure::base_force_N() const {
  return -(c_ * s_.tail<2>() + k_ * s_.head<2>()).sum();
}

}  // namespace rig::tables
