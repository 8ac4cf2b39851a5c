// The IIR building blocks: expansion to b/a, frequency response, and running a design sample by
// sample, checked against hand-multiplied polynomials, closed-form responses, the direct-form
// difference equation of thesis eq. 2.82, and sinusoidal steady state.
#include "hikz/iir_filter.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <numbers>
#include <random>

#include "hikz/chebyshev.h"
#include "support/allocation_counter.h"

using namespace hikz;

namespace {

constexpr double kEps = std::numeric_limits<double>::epsilon();
using Complex = std::complex<double>;

// Radius of the pole closest to the unit circle: it sets how slowly transients and rounding
// errors die away.
double slowest_pole_radius(const IirDesign& d) {
  double r = 0.0;
  for (const SecondOrderSection& s : d.sections) {
    // Roots of z^2 + a1 z + a2.
    const Complex disc = std::sqrt(Complex(s.a1 * s.a1 - 4.0 * s.a2, 0.0));
    r = std::max({r, std::abs((-s.a1 + disc) / 2.0), std::abs((-s.a1 - disc) / 2.0)});
  }
  return r;
}

// Bound on accumulated rounding relative to the signal's scale: each of the 5 multiply-adds per
// section rounds by eps (16 eps allowed for the design's own rounding too), and an error entering
// a pole pair of radius r is amplified at most by the l1 norm of its impulse response, 1/(1-r)^2.
double rounding_bound(const IirDesign& d) {
  const double r = slowest_pole_radius(d);
  return 16.0 * kEps * 5.0 * static_cast<double>(d.sections.size()) / ((1.0 - r) * (1.0 - r));
}

// Samples until a transient of the slowest pole has fallen below 1e-14 of its start, doubled to
// cover the n^k r^n growth of nearly repeated poles and residues above 1.
std::size_t settling_samples(const IirDesign& d) {
  const double r = slowest_pole_radius(d);
  return 2 * static_cast<std::size_t>(std::ceil(std::log(1e-14) / std::log(r)));
}

struct NamedDesign {
  const char* name;
  IirDesign design;
  double sample_rate_hz;
  double cutoff_hz;
};

std::vector<NamedDesign> example_designs() {
  return {
      {"thesis magnetometer: type I, N=3, 0.5 dB, 5 Hz LP at 100 Hz",
       design_chebyshev1({3, 0.5, 5.0, 100.0, FilterBand::kLowPass}), 100.0, 5.0},
      {"type II, N=5, 40 dB, 20 Hz LP at 100 Hz",
       design_chebyshev2({5, 40.0, 20.0, 100.0, FilterBand::kLowPass}), 100.0, 20.0},
      {"drift removal: type I, N=4, 1 dB, 0.5 Hz HP at 500 Hz",
       design_chebyshev1({4, 1.0, 0.5, 500.0, FilterBand::kHighPass}), 500.0, 0.5},
      {"type II, N=3, 30 dB, 0.5 Hz HP at 500 Hz",
       design_chebyshev2({3, 30.0, 0.5, 500.0, FilterBand::kHighPass}), 500.0, 0.5},
      {"type I, N=8, 0.1 dB, 10 Hz LP at 500 Hz",
       design_chebyshev1({8, 0.1, 10.0, 500.0, FilterBand::kLowPass}), 500.0, 10.0},
  };
}

}  // namespace

TEST(IirDesign, TransferFunctionMultipliesSectionsAndDropsTheCancellingOriginRoots) {
  // GIVEN (1 + z^-1) / (1 - 0.5 z^-1) and (1 + 2 z^-1 + z^-2) / (1 - z^-1 + 0.25 z^-2), the
  // first padded as a biquad with a zero and a pole at the origin
  const IirDesign d{{{1.0, 1.0, 0.0, -0.5, 0.0}, {1.0, 2.0, 1.0, -1.0, 0.25}}};
  // WHEN expanded
  const TransferFunction tf = d.transfer_function();
  // THEN b = (1 + z^-1)^3 and a = (1 - 0.5 z^-1)^3, by hand, with the common z^-1 removed
  EXPECT_EQ(tf.b, (std::vector<double>{1.0, 3.0, 3.0, 1.0}));
  EXPECT_EQ(tf.a, (std::vector<double>{1.0, -1.5, 0.75, -0.125}));
}

TEST(IirDesign, ResponseOfASectionMatchesItsPolynomialsAtDcQuarterRateAndNyquist) {
  const SecondOrderSection s{0.3, -0.2, 0.1, -0.6, 0.4};
  const IirDesign d{{s}};
  const double fs = 200.0;
  // GIVEN z = 1, z = j (z^-1 = -j) and z = -1 WHEN evaluated THEN the hand-reduced ratios
  EXPECT_NEAR(std::abs(d.response(0.0, fs) - Complex(0.2 / 0.8)), 0.0, 4 * kEps);
  EXPECT_DOUBLE_EQ(d.dc_gain(), 0.2 / 0.8);
  const Complex quarter = Complex(0.3 - 0.1, 0.2) / Complex(1.0 - 0.4, 0.6);
  EXPECT_NEAR(std::abs(d.response(fs / 4.0, fs) - quarter), 0.0, 8 * kEps);
  EXPECT_NEAR(std::abs(d.response(fs / 2.0, fs) - Complex(0.6 / 2.0)), 0.0, 8 * kEps);
}

TEST(IirFilter, DefaultFilterPassesTheInputThrough) {
  IirFilter f;
  EXPECT_EQ(f.step(1.25), 1.25);
  f.reset_to(3.0);
  EXPECT_EQ(f.step(-2.0), -2.0);
}

TEST(IirFilter, CascadeEqualsTheDirectFormDifferenceEquationOfThesisEq282) {
  for (const NamedDesign& nd : example_designs()) {
    SCOPED_TRACE(nd.name);
    // At order 8 the direct form's clustered poles are so sensitive to rounding of the ba
    // coefficients that the two realisations drift apart by ~4e-7 of the signal: the reason the
    // design is run as sections. Eq. 2.82 is compared at the orders the thesis uses (3 and 5).
    if (nd.design.sections.size() > 3) continue;
    // GIVEN the expanded b/a as eq. 2.82's difference equation,
    //   y[n] = sum_k q_k x[n-k] + sum_k k_k y[n-k], with q = b and k = -a[1..]
    const TransferFunction tf = nd.design.transfer_function();
    const std::size_t n = tf.a.size();
    std::vector<double> xs(n, 0.0), ys(n, 0.0);  // newest first
    IirFilter cascade(nd.design);
    std::mt19937_64 rng(7);
    std::normal_distribution<double> noise(0.0, 1.0);
    double worst = 0.0, peak = 0.0;
    // WHEN both run on the same white noise
    for (int i = 0; i < 4000; ++i) {
      const double x = noise(rng);
      std::rotate(xs.rbegin(), xs.rbegin() + 1, xs.rend());
      std::rotate(ys.rbegin(), ys.rbegin() + 1, ys.rend());
      xs[0] = x;
      double y = 0.0;
      for (std::size_t k = 0; k < n; ++k) y += tf.b[k] * xs[k];
      for (std::size_t k = 1; k < n; ++k) y -= tf.a[k] * ys[k];
      ys[0] = y;
      const double y_cascade = cascade.step(x);
      worst = std::max(worst, std::abs(y_cascade - y));
      peak = std::max(peak, std::abs(y));
    }
    // THEN they agree to the rounding of either realisation (the direct form is the worse one:
    // its coefficients are the large, cancelling ba terms, up to sum|a| of them)
    double a_sum = 0.0;
    for (double a : tf.a) a_sum += std::abs(a);
    EXPECT_LE(worst, rounding_bound(nd.design) * a_sum * std::max(peak, 1.0));
  }
}

TEST(IirFilter, SineInSteadyStateComesOutScaledAndShiftedByTheResponse) {
  for (const NamedDesign& nd : example_designs()) {
    for (double multiple : {0.3, 0.9, 1.0, 1.5, 3.0}) {
      const double f_hz = multiple * nd.cutoff_hz;
      SCOPED_TRACE(std::string(nd.name) + " at " + std::to_string(f_hz) + " Hz");
      // GIVEN a unit sine at f_hz, run past the slowest transient
      const Complex h = nd.design.response(f_hz, nd.sample_rate_hz);
      const auto sine = [&](std::size_t n, double phase) {
        const double cycles = std::fmod(f_hz * static_cast<double>(n) / nd.sample_rate_hz, 1.0);
        return std::sin(2.0 * std::numbers::pi * cycles + phase);
      };
      IirFilter f(nd.design);
      const std::size_t settle = settling_samples(nd.design);
      for (std::size_t n = 0; n < settle; ++n) f.step(sine(n, 0.0));
      // WHEN filtering goes on THEN y[n] = |H| sin(w n + arg H), sample by sample
      double worst = 0.0;
      for (std::size_t n = settle; n < settle + 4000; ++n)
        worst =
            std::max(worst, std::abs(f.step(sine(n, 0.0)) - std::abs(h) * sine(n, std::arg(h))));
      EXPECT_LE(worst, rounding_bound(nd.design) + 1e-12) << "settled after " << settle;
    }
  }
}

TEST(IirFilter, ResetToAConstantLeavesNoTransientForThatConstant) {
  for (const NamedDesign& nd : example_designs()) {
    SCOPED_TRACE(nd.name);
    for (double c : {1.0, -48.0e-6, 9.81}) {
      // GIVEN a filter set to the steady state of c
      IirFilter f(nd.design);
      f.reset_to(c);
      // WHEN c keeps coming THEN the output is the DC gain times c from the first sample on
      // (1 or 1/sqrt(1+eps^2) for the low-passes, 0 for the high-passes)
      const double expected = nd.design.dc_gain() * c;
      double worst = 0.0;
      for (int n = 0; n < 5000; ++n) worst = std::max(worst, std::abs(f.step(c) - expected));
      EXPECT_LE(worst, rounding_bound(nd.design) * std::abs(c));
    }
  }
}

TEST(IirFilter, ResetForgetsThePastAndStartsFromRest) {
  const IirDesign d = design_chebyshev1({3, 0.5, 5.0, 100.0, FilterBand::kLowPass});
  IirFilter used(d), fresh(d);
  for (int n = 0; n < 100; ++n) used.step(std::sin(0.3 * n));
  // GIVEN a filter that has seen data WHEN reset THEN its impulse response is a fresh filter's
  used.reset();
  for (int n = 0; n < 50; ++n) {
    const double x = n == 0 ? 1.0 : 0.0;
    EXPECT_EQ(used.step(x), fresh.step(x));
  }
}

TEST(IirFilter, StepDoesNoHeapWork) {
  const long at_start = test_support::allocations();
  IirFilter f(design_chebyshev1({8, 0.5, 5.0, 100.0, FilterBand::kLowPass}));
  ASSERT_GT(test_support::allocations(), at_start) << "the allocation counter is not in use";
  IirFilter3 f3(design_chebyshev2({5, 40.0, 5.0, 100.0, FilterBand::kLowPass}));
  // GIVEN constructed filters WHEN stepped and reset THEN not one allocation happens
  const long before = test_support::allocations();
  double sink = 0.0;
  for (int n = 0; n < 1000; ++n) sink += f.step(1.0) + f3.step(Vec3(1.0, 2.0, 3.0)).sum();
  f.reset_to(2.0);
  f3.reset_to(Vec3::Ones());
  EXPECT_EQ(test_support::allocations(), before);
  EXPECT_TRUE(std::isfinite(sink));
}

TEST(IirFilter3, FiltersEachAxisExactlyAsAScalarFilter) {
  const IirDesign d = design_chebyshev1({3, 0.5, 5.0, 100.0, FilterBand::kLowPass});
  IirFilter3 vec(d);
  IirFilter x(d), y(d), z(d);
  const Vec3 start(20e-6, -5e-6, 43e-6);  // a magnetometer reading, T
  vec.reset_to(start);
  x.reset_to(start.x());
  y.reset_to(start.y());
  z.reset_to(start.z());
  for (int n = 0; n < 200; ++n) {
    // GIVEN the same samples per axis WHEN filtered THEN bit-identical to one filter per axis
    const Vec3 m_b = start + Vec3(std::sin(0.1 * n), std::cos(0.2 * n), 0.5) * 1e-6;
    const Vec3 out = vec.step(m_b);
    EXPECT_EQ(out.x(), x.step(m_b.x()));
    EXPECT_EQ(out.y(), y.step(m_b.y()));
    EXPECT_EQ(out.z(), z.step(m_b.z()));
  }
}
