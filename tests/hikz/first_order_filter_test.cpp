// First-order filters of ZUPT (eqs. 2.90-2.93) and the gravity filter (eq. 2.72) against the
// continuous RC step responses, with the discretisation error bounded analytically.
//
// With h = dt / RC, both discrete RC filters decay by (1 + h)^-1 per sample: the low-pass
// because 1 - gamma_LP = RC / (RC + dt), the high-pass because gamma_HP = RC / (RC + dt). The
// continuous decay over one sample is e^-h. With u = t / RC = n h,
//   e_n = (1 + h)^-n - e^-u,
// and since h - h^2/2 <= ln(1 + h) <= h:
//   0 <= e_n <= e^{-u (1 - h/2)} - e^-u <= (h/2) u e^{-u (1 - h/2)} <= h / (2 e (1 - h/2)),
// using 1 - e^-x <= x and max_u u e^{-a u} = 1 / (a e). Expanding to second order in h, the
// worst error (at t = RC) is h/(2e) (1 - 5h/12) and the bound h/(2e) (1 + h/2): the worst error
// is at least (1 - h) times the bound, so a test can check both sides of it.
#include "hikz/first_order_filter.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

using namespace hikz;

namespace {

constexpr double kEps = std::numeric_limits<double>::epsilon();

double discretisation_bound(double dt_s, double rc_s) {
  const double h = dt_s / rc_s;
  return h / (2.0 * std::numbers::e * (1.0 - h / 2.0));
}

struct StepError {
  double min = std::numeric_limits<double>::infinity();
  double max = -std::numeric_limits<double>::infinity();
  void add(double e) {
    min = std::min(min, e);
    max = std::max(max, e);
  }
};

}  // namespace

TEST(FirstOrderLowPass, UnitStepFollowsOneMinusExpWithinTheDerivedDiscretisationError) {
  for (double rc_s : {0.05, 0.1, 1.0})
    for (double dt_s : {0.002, 0.01}) {
      // GIVEN a low-pass at rest at 0
      FirstOrderLowPass lp(rc_s);
      lp.reset(0.0);
      // WHEN a unit step arrives at t = 0 and runs for 10 RC
      StepError err;
      for (int n = 1; n * dt_s <= 10.0 * rc_s; ++n) {
        const double y = lp.step(1.0, dt_s);
        err.add((1.0 - std::exp(-n * dt_s / rc_s)) - y);
      }
      // THEN it lags 1 - exp(-t/RC) by 0 .. h/(2e(1-h/2)), and the worst lag nearly reaches that
      const double bound = discretisation_bound(dt_s, rc_s);
      EXPECT_GE(err.min, -16 * kEps) << rc_s << " " << dt_s;
      EXPECT_LE(err.max, bound) << rc_s << " " << dt_s;
      EXPECT_GE(err.max, (1.0 - dt_s / rc_s) * bound) << rc_s << " " << dt_s;
    }
}

TEST(FirstOrderLowPass, FirstSampleStartsTheFilterWithoutATransient) {
  // GIVEN a fresh low-pass WHEN its first sample is 9.81 THEN it outputs 9.81, and stays there
  FirstOrderLowPass lp(0.1);
  EXPECT_EQ(lp.step(9.81, 0.002), 9.81);
  EXPECT_EQ(lp.step(9.81, 0.002), 9.81);
  EXPECT_EQ(lp.value(), 9.81);
}

TEST(FirstOrderHighPass, UnitStepDecaysAsExpWithinTheDerivedDiscretisationError) {
  for (double rc_s : {0.05, 0.1, 1.0})
    for (double dt_s : {0.002, 0.01}) {
      // GIVEN a high-pass that has seen 0
      FirstOrderHighPass hp(rc_s);
      EXPECT_EQ(hp.step(0.0, dt_s), 0.0);
      // WHEN the input steps to 1 at t = 0 (this sample is n = 1, t = dt)
      StepError err;
      for (int n = 1; n * dt_s <= 10.0 * rc_s; ++n) {
        const double y = hp.step(1.0, dt_s);
        err.add(y - std::exp(-n * dt_s / rc_s));
      }
      // THEN it exceeds exp(-t/RC) by 0 .. h/(2e(1-h/2)), the worst excess nearly reaching that
      const double bound = discretisation_bound(dt_s, rc_s);
      EXPECT_GE(err.min, -16 * kEps) << rc_s << " " << dt_s;
      EXPECT_LE(err.max, bound) << rc_s << " " << dt_s;
      EXPECT_GE(err.max, (1.0 - dt_s / rc_s) * bound) << rc_s << " " << dt_s;
    }
}

TEST(FirstOrderHighPass, RampSettlesAtSlopeTimesRcAsTheContinuousFilterDoes) {
  // GIVEN a ramp of slope s through a high-pass WHEN settled THEN y = s RC: the fixed point of
  // y = gamma (y + s dt) is gamma s dt / (1 - gamma) = s RC exactly, with no discretisation error
  const double rc_s = 0.2, dt_s = 0.002, slope = 3.0;
  FirstOrderHighPass hp(rc_s);
  double y = 0.0;
  for (int n = 0; n < 20000; ++n) y = hp.step(slope * n * dt_s, dt_s);
  EXPECT_NEAR(y, slope * rc_s, 1e-9);
}

TEST(FirstOrderHighPass, ResetForgetsThePreviousInput) {
  FirstOrderHighPass hp(0.5);
  hp.step(0.0, 0.01);
  hp.step(5.0, 0.01);
  // GIVEN a reset WHEN the next sample is large THEN it primes the filter instead of a step
  hp.reset();
  EXPECT_EQ(hp.step(100.0, 0.01), 0.0);
  EXPECT_EQ(hp.step(100.0, 0.01), 0.0);
}

TEST(GravityFilter, ConvergesGeometricallyFromItsStartToTheConstantInput) {
  // GIVEN g_f starting at g0 and a constant specific force a (eq. 2.72)
  const double lambda = 0.99;
  GravityFilter gf(lambda);
  const Vec3 g0(0.0, 0.0, -9.81), a(0.5, -1.2, -9.6);
  gf.reset(g0);
  for (int n = 1; n <= 2000; ++n) {
    const Vec3 g = gf.step(a);
    // THEN g_f[n] = L^n g0 + (1 - L^n) a, i.e. exp(-t/tau) with tau = -dt / ln L; the rounding
    // of each step is contracted by L, so it stays below 4 eps |a| / (1 - L)
    const double ln = std::pow(lambda, n);
    EXPECT_LT((g - (ln * g0 + (1.0 - ln) * a)).norm(), 4 * kEps * a.norm() / (1.0 - lambda)) << n;
  }
}

TEST(GravityFilter, FirstSampleStartsTheFilterAndMagnitudeIsTheEuclideanNorm) {
  GravityFilter gf(0.95);
  // GIVEN a fresh filter WHEN the first sample is (3, 4, 12) THEN it is taken as is
  const Vec3 f_b(3.0, 4.0, 12.0);
  EXPECT_EQ(gf.step(f_b), f_b);
  // AND its magnitude is sqrt(3^2 + 4^2 + 12^2) = 13, not the printed eq. 2.73's |3 + 4 + 12|
  EXPECT_DOUBLE_EQ(gf.magnitude(), 13.0);
}
