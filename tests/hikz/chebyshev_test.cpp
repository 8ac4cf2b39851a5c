// Chebyshev designs against two independent oracles: scipy.signal's coefficients (fixtures
// generated once, tests/hikz/fixtures/make_chebyshev_fixtures.py) and the closed-form
// magnitudes of thesis eqs. 2.76-2.80 mapped through the bilinear frequency warping.
#include "hikz/chebyshev.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <numbers>
#include <stdexcept>

#include "hikz/fixtures/chebyshev_fixtures.h"

using namespace hikz;

namespace {

constexpr double kEps = std::numeric_limits<double>::epsilon();

// Both sides compute the roots from the same closed forms (no iterative root finding), so they
// differ only by rounding: a few ulp per root (complex division and sinh/exp may round
// differently), budgeted as 16 eps. Multiplying out n roots of modulus <= 1 adds those errors
// with weights bounded by the coefficients of (1 + z^-1)^n, at most 2^n in sum, giving
// 16 eps n 2^n relative to the largest coefficient: 2.8e-14 for a section (n = 2), 1.8e-12 at
// order 8. A wrong design step (gain, warping, pairing) is off by 1e-6 or far more.
double expansion_tolerance(int n_roots) { return 16.0 * kEps * n_roots * std::pow(2.0, n_roots); }

double max_abs(const std::vector<double>& v) {
  double m = 0.0;
  for (double x : v) m = std::max(m, std::abs(x));
  return m;
}

ChebyshevSettings settings_of(const fixtures::ChebyshevReference& c) {
  return {c.order, c.ripple_db, c.cutoff_hz, c.sample_rate_hz,
          c.high_pass ? FilterBand::kHighPass : FilterBand::kLowPass};
}

IirDesign design_of(const fixtures::ChebyshevReference& c) {
  return c.type == 1 ? design_chebyshev1(settings_of(c)) : design_chebyshev2(settings_of(c));
}

std::string name_of(const fixtures::ChebyshevReference& c) {
  return "type " + std::to_string(c.type) + (c.high_pass ? " HP" : " LP") + " N=" +
         std::to_string(c.order) + " ripple=" + std::to_string(c.ripple_db) +
         " dB fc=" + std::to_string(c.cutoff_hz) + " Hz fs=" + std::to_string(c.sample_rate_hz) +
         " Hz (" + c.why + ")";
}

// Normalised frequency of the analog prototype that the digital design shows at f_hz: the
// bilinear transform maps digital f to analog 2 fs tan(pi f / fs) and the design pre-warped the
// cutoff the same way; a high-pass substitutes s -> wc / s, which inverts the ratio.
double prototype_frequency(const fixtures::ChebyshevReference& c, double f_hz) {
  const double ratio = std::tan(std::numbers::pi * f_hz / c.sample_rate_hz) /
                       std::tan(std::numbers::pi * c.cutoff_hz / c.sample_rate_hz);
  return c.high_pass ? 1.0 / ratio : ratio;
}

double analytic_magnitude(const fixtures::ChebyshevReference& c, double f_hz) {
  const double x = prototype_frequency(c, f_hz);
  return c.type == 1 ? chebyshev1_analog_magnitude(c.order, c.ripple_db, x)
                     : chebyshev2_analog_magnitude(c.order, c.ripple_db, x);
}

// Relative sensitivity of |H(e^jw)| to relative perturbations of the coefficients: per section
// sum|b| / |B(e^jw)| + sum|a| / |A(e^jw)|, the first-order rounding bound of evaluating each
// polynomial (each coefficient perturbed by its own relative error).
double evaluation_condition(const IirDesign& d, double f_hz, double fs_hz) {
  const std::complex<double> zi = std::polar(1.0, -2.0 * std::numbers::pi * f_hz / fs_hz);
  double cond = 0.0;
  for (const SecondOrderSection& s : d.sections) {
    const double b_sum = std::abs(s.b0) + std::abs(s.b1) + std::abs(s.b2);
    const double a_sum = 1.0 + std::abs(s.a1) + std::abs(s.a2);
    cond += b_sum / std::abs(s.b0 + s.b1 * zi + s.b2 * zi * zi);
    cond += a_sum / std::abs(1.0 + s.a1 * zi + s.a2 * zi * zi);
  }
  return cond;
}

}  // namespace

TEST(ChebyshevDesign, SectionsMatchScipySosForEveryReferenceCase) {
  for (const auto& c : fixtures::chebyshev_references()) {
    SCOPED_TRACE(name_of(c));
    // GIVEN scipy's sos for the case WHEN we design the same filter
    const IirDesign d = design_of(c);
    // THEN the sections come in the same order with the same coefficients
    ASSERT_EQ(d.sections.size(), c.sos.size());
    const double tol = expansion_tolerance(2);
    for (std::size_t i = 0; i < c.sos.size(); ++i) {
      const std::vector<double>& r = c.sos[i];
      ASSERT_EQ(r[3], 1.0);
      const double b_scale = max_abs({r[0], r[1], r[2]});
      const double a_scale = max_abs({r[3], r[4], r[5]});
      EXPECT_NEAR(d.sections[i].b0, r[0], tol * b_scale) << "section " << i;
      EXPECT_NEAR(d.sections[i].b1, r[1], tol * b_scale) << "section " << i;
      EXPECT_NEAR(d.sections[i].b2, r[2], tol * b_scale) << "section " << i;
      EXPECT_NEAR(d.sections[i].a1, r[4], tol * a_scale) << "section " << i;
      EXPECT_NEAR(d.sections[i].a2, r[5], tol * a_scale) << "section " << i;
    }
  }
}

TEST(ChebyshevDesign, TransferFunctionMatchesScipyBaForEveryReferenceCase) {
  for (const auto& c : fixtures::chebyshev_references()) {
    SCOPED_TRACE(name_of(c));
    // GIVEN scipy's b/a WHEN our sections are multiplied out
    const TransferFunction tf = design_of(c).transfer_function();
    // THEN there are N+1 coefficients each (the odd-order padding cancels) and they agree
    ASSERT_EQ(tf.b.size(), c.b.size());
    ASSERT_EQ(tf.a.size(), c.a.size());
    EXPECT_EQ(tf.a[0], 1.0);
    const double tol = expansion_tolerance(c.order);
    for (std::size_t i = 0; i < c.b.size(); ++i)
      EXPECT_NEAR(tf.b[i], c.b[i], tol * max_abs(c.b)) << "b[" << i << "]";
    for (std::size_t i = 0; i < c.a.size(); ++i)
      EXPECT_NEAR(tf.a[i], c.a[i], tol * max_abs(c.a)) << "a[" << i << "]";
  }
}

TEST(ChebyshevDesign, DigitalMagnitudeEqualsAnalyticFormulaThroughBilinearWarping) {
  // Frequencies as multiples of the cutoff: deep passband, ripple band, the edge, transition
  // and stopband, on both sides for high-passes.
  const double multiples[] = {0.02, 0.1, 0.3, 0.5, 0.7, 0.9, 0.99, 1.0, 1.01, 1.1, 1.5, 2.0, 4.0,
                              10.0, 50.0};
  for (const auto& c : fixtures::chebyshev_references()) {
    SCOPED_TRACE(name_of(c));
    const IirDesign d = design_of(c);
    const double stopband_level = c.type == 2 ? std::pow(10.0, -c.ripple_db / 20.0) : 0.0;
    for (double m : multiples) {
      const double f_hz = m * c.cutoff_hz;
      if (f_hz >= 0.499 * c.sample_rate_hz) continue;
      // GIVEN the analytic magnitude of the prototype at the warped frequency
      const double expected = analytic_magnitude(c, f_hz);
      // WHEN the digital design is evaluated on the unit circle THEN it equals eq. 2.76 / 2.79
      const double got = std::abs(d.response(f_hz, c.sample_rate_hz));
      // Budget: 16 eps per coefficient (design and evaluation rounding) times the evaluation's
      // condition number, which is large next to the zeros at z = +-1 and poles near z = 1; and
      // for type II the analytic side's own error next to a zero of C_N, N eps times eps_II.
      const double tol = 16.0 * kEps *
                         (evaluation_condition(d, f_hz, c.sample_rate_hz) * expected +
                          c.order * stopband_level);
      EXPECT_NEAR(got, expected, tol) << "f = " << f_hz << " Hz";
    }
  }
}

TEST(ChebyshevDesign, TypeOneGainIsMinusRippleAtCutoffAndEvenOrdersStartAtTheRippleFloor) {
  for (int order : {1, 2, 3, 4, 5, 8}) {
    for (FilterBand band : {FilterBand::kLowPass, FilterBand::kHighPass}) {
      // GIVEN a 1 dB type I design at 5 Hz, 100 Hz sampling
      const double ripple_db = 1.0;
      const ChebyshevSettings s{order, ripple_db, 5.0, 100.0, band};
      const IirDesign d = design_chebyshev1(s);
      const double floor = std::pow(10.0, -ripple_db / 20.0);
      // WHEN evaluated at the band edge THEN the gain is exactly -ripple dB (eq. 2.76, C_N(1)=1)
      EXPECT_NEAR(std::abs(d.response(5.0, 100.0)), floor, 1e-12) << order;
      // AND at the passband centre (DC or Nyquist) even orders sit at the bottom of a ripple,
      // 1/sqrt(1 + eps^2) = 10^(-ripple/20), odd orders at 1 (C_N(0) = 0, C_N(inf) -> inf)
      const double centre_hz = band == FilterBand::kLowPass ? 0.0 : 50.0;
      const double expected = order % 2 == 0 ? floor : 1.0;
      EXPECT_NEAR(std::abs(d.response(centre_hz, 100.0)), expected, 1e-12) << order;
    }
  }
}

TEST(ChebyshevDesign, TypeTwoGainIsMinusAttenuationAtStopbandEdgeAndUnityInPassband) {
  for (int order : {1, 2, 3, 4, 5, 8}) {
    for (FilterBand band : {FilterBand::kLowPass, FilterBand::kHighPass}) {
      const double attenuation_db = 40.0;
      const ChebyshevSettings s{order, attenuation_db, 10.0, 100.0, band};
      const IirDesign d = design_chebyshev2(s);
      // GIVEN type II at its stopband edge THEN the gain is -attenuation dB (eq. 2.79, C_N(1)=1)
      EXPECT_NEAR(std::abs(d.response(10.0, 100.0)), std::pow(10.0, -attenuation_db / 20.0),
                  1e-12)
          << order;
      // AND the passband centre passes unity: no passband ripple in type II
      const double centre_hz = band == FilterBand::kLowPass ? 0.0 : 50.0;
      EXPECT_NEAR(std::abs(d.response(centre_hz, 100.0)), 1.0, 1e-12) << order;
    }
  }
}

TEST(ChebyshevPolynomial, MatchesTheThreeTermRecurrenceInsideAndOutsideTheUnitInterval) {
  // GIVEN C_0 = 1, C_1 = x, C_{n+1} = 2x C_n - C_{n-1} (an independent definition)
  for (double x : {-3.0, -1.5, -1.0, -0.7, -0.2, 0.0, 0.3, 0.99, 1.0, 1.01, 2.0, 10.0}) {
    double prev = 1.0, cur = x;
    for (int n = 0; n <= 10; ++n) {
      const double expected = n == 0 ? 1.0 : cur;
      // WHEN evaluated by the trigonometric/hyperbolic form THEN equal to the recurrence, to
      // a few ulp of the value times the order (each recurrence step rounds once)
      EXPECT_NEAR(chebyshev_polynomial(n, x), expected,
                  64.0 * kEps * (n + 1) * std::max(1.0, std::abs(expected)))
          << "n=" << n << " x=" << x;
      if (n >= 1) {
        const double next = 2.0 * x * cur - prev;
        prev = cur;
        cur = next;
      }
    }
  }
}

TEST(ChebyshevAnalogMagnitude, TypeTwoIsTypeOneReflectedAsThesisEq278Squared) {
  // The printed eq. 2.78 "F = 1 - G" only holds for squared magnitudes with the frequency
  // inverted: |F(w)|^2 = 1 - |G(ws/w)|^2, when the type I ripple gives the same epsilon as
  // eq. 2.80 does for the type II attenuation.
  for (int order : {1, 2, 3, 5, 8})
    for (double x : {0.05, 0.5, 0.9, 1.0, 1.3, 3.0, 20.0}) {
      const double attenuation_db = 30.0;
      const double eps2 = 1.0 / std::sqrt(std::pow(10.0, attenuation_db / 10.0) - 1.0);
      const double ripple_i_db = 10.0 * std::log10(1.0 + eps2 * eps2);  // inverts eq. 2.77
      const double g = chebyshev1_analog_magnitude(order, ripple_i_db, 1.0 / x);
      const double f = chebyshev2_analog_magnitude(order, attenuation_db, x);
      EXPECT_NEAR(f * f, 1.0 - g * g, 1e-12) << order << " " << x;
    }
}

TEST(ChebyshevDesign, RejectsSettingsOutsideTheirDomain) {
  EXPECT_THROW(design_chebyshev1({0, 0.5, 5.0, 100.0, FilterBand::kLowPass}), std::invalid_argument);
  EXPECT_THROW(design_chebyshev1({3, 0.0, 5.0, 100.0, FilterBand::kLowPass}), std::invalid_argument);
  EXPECT_THROW(design_chebyshev2({3, 40.0, 50.0, 100.0, FilterBand::kLowPass}), std::invalid_argument);
  EXPECT_THROW(design_chebyshev2({3, 40.0, 0.0, 100.0, FilterBand::kHighPass}), std::invalid_argument);
  EXPECT_THROW(chebyshev_polynomial(-1, 0.5), std::invalid_argument);
}
