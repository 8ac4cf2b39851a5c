// The two-storey frame against closed forms: the 2x2 eigenvalues, the Rayleigh damping ratios,
// the static deflection and the steady-state transmissibility solved by Cramer's rule.
#include "rig/tables/two_dof_structure.h"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <complex>
#include <numbers>

namespace rig::tables {
namespace {

constexpr double kPi = std::numbers::pi;

// w^2 = (b -+ sqrt(b^2 - 4c)) / 2 with b = (k1 + k2)/m1 + k2/m2, c = k1 k2 / (m1 m2).
Eigen::Vector2d analytic_frequencies_hz(const scenario::StructureSettings& s) {
  const double b = (s.k1_Npm + s.k2_Npm) / s.m1_kg + s.k2_Npm / s.m2_kg;
  const double c = s.k1_Npm * s.k2_Npm / (s.m1_kg * s.m2_kg);
  const double d = std::sqrt(b * b - 4.0 * c);
  return Eigen::Vector2d(std::sqrt((b - d) / 2.0), std::sqrt((b + d) / 2.0)) / (2.0 * kPi);
}

// Top-floor absolute / base displacement: (K + iwC - w^2 M) z = w^2 M 1 by Cramer's rule.
std::complex<double> cramer_transmissibility(const scenario::StructureSettings& s, double alpha,
                                             double beta, double f) {
  using C = std::complex<double>;
  const double w = 2.0 * kPi * f;
  const C iw(0.0, w);
  const double k11 = s.k1_Npm + s.k2_Npm, k12 = -s.k2_Npm, k22 = s.k2_Npm;
  const C d11 = k11 + iw * (alpha * s.m1_kg + beta * k11) - w * w * s.m1_kg;
  const C d12 = k12 + iw * (beta * k12);
  const C d22 = k22 + iw * (alpha * s.m2_kg + beta * k22) - w * w * s.m2_kg;
  const C r1 = w * w * s.m1_kg, r2 = w * w * s.m2_kg;
  const C z2 = (d11 * r2 - d12 * r1) / (d11 * d22 - d12 * d12);
  return 1.0 + z2;
}

TEST(TwoDofStructure, NaturalFrequenciesMatchTheAnalyticEigenvalues) {
  for (const auto& s :
       {scenario::StructureSettings{}, scenario::StructureSettings{0.3, 0.7, 800.0, 400.0, 0.05}}) {
    const Eigen::Vector2d f = natural_frequencies_hz(s), a = analytic_frequencies_hz(s);
    EXPECT_NEAR(f(0), a(0), 1e-9 * a(0));
    EXPECT_NEAR(f(1), a(1), 1e-9 * a(1));
  }
}

TEST(TwoDofStructure, DefaultModesLieOutsideTheThesisBand) {
  // The defaults are meant to keep 4.87-8.92 Hz between the modes (docs/shaking-table.md).
  const Eigen::Vector2d f = natural_frequencies_hz(scenario::StructureSettings{});
  EXPECT_GT(f(0), 3.0);
  EXPECT_LT(f(0), 4.0);
  EXPECT_GT(f(1), 8.92 * 1.25);
}

TEST(TwoDofStructure, RayleighDampingGivesBothModesZeta) {
  scenario::StructureSettings s;
  s.zeta = 0.03;
  const TwoDofStructure st(s, 1e-3);
  Eigen::EigenSolver<TwoDofStructure::Mat4> es(st.continuous_a());
  const Eigen::Vector2d f = analytic_frequencies_hz(s);
  for (int i = 0; i < 4; ++i) {
    const std::complex<double> l = es.eigenvalues()(i);
    // Poles -zeta w_n +- i w_n sqrt(1 - zeta^2): |l| = w_n and -Re(l) / |l| = zeta.
    EXPECT_NEAR(-l.real() / std::abs(l), 0.03, 1e-9);
    const double fn = std::abs(l) / (2.0 * kPi);
    EXPECT_TRUE(std::abs(fn - f(0)) < 1e-6 || std::abs(fn - f(1)) < 1e-6) << fn;
  }
}

TEST(TwoDofStructure, AConstantBaseAccelerationSettlesToTheStaticDeflection) {
  // K z = -M 1 a: z1 = -(m1 + m2) a / k1, z2 = z1 - m2 a / k2.
  scenario::StructureSettings s;
  s.zeta = 0.5;  // heavy damping: settled within a few seconds
  TwoDofStructure st(s, 1e-3);
  const double a = 2.0;
  for (int i = 0; i < 20000; ++i) st.advance(a);
  const double z1 = -(s.m1_kg + s.m2_kg) * a / s.k1_Npm;
  EXPECT_NEAR(st.relative_position_m(0), z1, 1e-9);
  EXPECT_NEAR(st.relative_position_m(1), z1 - s.m2_kg * a / s.k2_Npm, 1e-9);
  // Then the structure moves with the base: every floor accelerates at a, the base pushes M a.
  EXPECT_NEAR(st.absolute_acceleration_mps2(1), a, 1e-6);
  EXPECT_NEAR(st.base_force_N(), (s.m1_kg + s.m2_kg) * a, 1e-6);
}

TEST(TwoDofStructure, SteadyStateTransmissibilityMatchesTheFrequencyResponse) {
  const scenario::StructureSettings s;
  const double dt = 1e-3;
  for (double f : {2.0, 4.87, 8.92, 20.0}) {
    TwoDofStructure st(s, dt);
    EXPECT_NEAR(std::abs(top_transmissibility(s, f)),
                std::abs(cramer_transmissibility(s, st.rayleigh_alpha(), st.rayleigh_beta(), f)),
                1e-12);
    // Base x_b = X sin(w t), a_b = -w^2 X sin(w t), held over each tick at its mid-point value.
    // The staircase's fundamental is short by (w dt)^2 / 24 of the base motion, which shows in
    // the relative displacement z2 ~ -x_b, so the error scales with X, not with |T| X.
    const double w = 2.0 * kPi * f, X = 1e-3;
    // The slowest transient decays as exp(-zeta w1 t) = exp(-0.43 t): < 1e-6 after 35 s.
    const int settle = static_cast<int>(35.0 / dt), periods = static_cast<int>(std::ceil(2.0 * f));
    double peak = 0.0;
    const int total = settle + static_cast<int>(periods / f / dt);
    for (int i = 0; i < total; ++i) {
      const double tm = (i + 0.5) * dt;
      st.advance(-w * w * X * std::sin(w * tm));
      const double t = (i + 1) * dt;
      if (i >= settle)
        peak = std::max(peak, std::abs(X * std::sin(w * t) + st.relative_position_m(1)));
    }
    const double expected =
        std::abs(cramer_transmissibility(s, st.rayleigh_alpha(), st.rayleigh_beta(), f)) * X;
    // Twice the hold error, plus sampling the peak at dt (1 - cos(w dt / 2) of it).
    const double tol = X * (w * dt) * (w * dt) / 12.0 + expected * (1.0 - std::cos(w * dt / 2.0));
    EXPECT_NEAR(peak, expected, tol) << f << " Hz";
  }
}

}  // namespace
}  // namespace rig::tables
