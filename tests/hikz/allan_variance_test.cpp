#include "hikz/allan_variance.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "hikz/imu_noise.h"

namespace {

/// White noise of one-sided density N sampled at fs: sigma = N sqrt(fs / 2) (hikz/imu_noise.h).
std::vector<double> white_noise(double density, double fs, std::size_t n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> n01;
  std::vector<double> y(n);
  const double sigma = hikz::per_sample_sigma(density, fs);
  for (auto& v : y) v = sigma * n01(rng);
  return y;
}

/// A random walk driven by white noise of one-sided density K: the two-sided PSD is K^2 / 2,
/// so each step of dt adds K sqrt(dt / 2) of spread.
std::vector<double> random_walk(double density, double fs, std::size_t n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> n01;
  std::vector<double> y(n);
  const double step = density * std::sqrt(1.0 / fs / 2.0);
  double x = 0.0;
  for (auto& v : y) v = (x += step * n01(rng));
  return y;
}

}  // namespace

TEST(AllanDeviation, WhiteNoiseFollowsNOverSqrtTwoTau) {
  // GIVEN 2000 s of white noise of one-sided density N = 1e-3 unit/sqrt(Hz) at 100 Hz
  const double N = 1e-3, fs = 100.0;
  const auto y = white_noise(N, fs, 200000, 11);
  // WHEN its Allan deviation is taken at tau = 1 s
  const std::size_t m_1s[] = {100};
  const auto at_1s = hikz::allan_deviation(y, fs, m_1s);
  // THEN it is N / sqrt(2 tau) = 7.07e-4. With ~3000 equivalent degrees of freedom the estimate
  // scatters by ~1.3 %; 5 % is four of those.
  ASSERT_EQ(at_1s.size(), 1u);
  EXPECT_DOUBLE_EQ(at_1s[0].tau_s, 1.0);
  EXPECT_NEAR(at_1s[0].deviation, N / std::sqrt(2.0), 0.05 * N / std::sqrt(2.0));
  // AND at every octave tau with at least 100 clusters it is on the same line, within four
  // times the scatter of an overlapping estimate of white noise: 1 / sqrt(2 edf) with
  // edf ~ 1.5 clusters (Howe's approximation for white FM, m << n)
  for (const auto& p : hikz::allan_deviation(y, fs)) {
    if (p.clusters < 100) continue;
    const double expected = N / std::sqrt(2.0 * p.tau_s);
    const double scatter = 1.0 / std::sqrt(3.0 * static_cast<double>(p.clusters));
    EXPECT_NEAR(p.deviation, expected, 4.0 * scatter * expected) << "tau " << p.tau_s;
  }
}

TEST(AllanDeviation, OctaveTausStopWhereOneSecondDifferenceRemains) {
  const std::vector<double> y(10, 1.0);
  const auto pts = hikz::allan_deviation(y, 1.0);
  ASSERT_EQ(pts.size(), 3u);                              // m = 1, 2, 4 (2m <= 10)
  EXPECT_EQ(pts.back().terms, 3u);                        // 10 + 1 - 8
  for (const auto& p : pts) EXPECT_EQ(p.deviation, 0.0);  // a constant has no Allan variance
}

TEST(AllanDeviation, TheWhiteNoiseFitReturnsTheOneSidedDensity) {
  const double N = 2.5e-3, fs = 200.0;
  const auto y = white_noise(N, fs, 400000, 3);
  const auto fit = hikz::fit_allan_noise(hikz::allan_deviation(y, fs));
  ASSERT_TRUE(fit.white_ieee && fit.white_density);
  EXPECT_NEAR(*fit.white_ieee, N / std::sqrt(2.0), 0.03 * N);
  EXPECT_NEAR(*fit.white_density, N, 0.03 * N);
  // A white series still falls at its longest tau: it has no rate random walk region.
  EXPECT_FALSE(fit.rate_random_walk_ieee.has_value());
}

TEST(AllanDeviation, ARandomWalkFollowsKSqrtTauOverThree) {
  // GIVEN a random walk of one-sided density K = 1e-4 unit/s/sqrt(Hz), 2000 s at 100 Hz
  const double K = 1e-4, fs = 100.0;
  const auto y = random_walk(K, fs, 200000, 5);
  // THEN its Allan deviation at 3 s is K_ieee = K / sqrt(2) (sigma = K_ieee sqrt(tau / 3)).
  // The estimate at 3 s has ~600 equivalent degrees of freedom (~3 %); 10 % bounds it.
  const std::size_t m_3s[] = {300};
  const auto at_3s = hikz::allan_deviation(y, fs, m_3s);
  EXPECT_NEAR(at_3s[0].deviation, K / std::sqrt(2.0), 0.10 * K / std::sqrt(2.0));
  const auto fit = hikz::fit_allan_noise(hikz::allan_deviation(y, fs));
  ASSERT_TRUE(fit.rate_random_walk_density);
  EXPECT_NEAR(*fit.rate_random_walk_density, K, 0.10 * K);
  EXPECT_FALSE(fit.white_ieee.has_value());
}

TEST(AllanDeviation, TheBiasInstabilityIsTheFloorOver0664) {
  // GIVEN white noise N plus a rate random walk K: sigma^2 = N_i^2 / tau + K_i^2 tau / 3 with
  // N_i = N / sqrt(2), K_i = K / sqrt(2). Its minimum is at tau* = sqrt(3) N_i / K_i = 173 s,
  // sigma_min^2 = 2 N_i K_i / sqrt(3): a known floor to read B = sigma_min / 0.664 from.
  const double N = 1e-3, K = 1e-5, fs = 10.0;
  const std::size_t n = 500000;  // 50000 s: ~300 clusters at tau*
  auto y = white_noise(N, fs, n, 21);
  const auto rw = random_walk(K, fs, n, 22);
  for (std::size_t i = 0; i < n; ++i) y[i] += rw[i];
  const double Ni = N / std::sqrt(2.0), Ki = K / std::sqrt(2.0);
  const double sigma_min = std::sqrt(2.0 * Ni * Ki / std::sqrt(3.0));
  const double tau_min = std::sqrt(3.0) * Ni / Ki;
  // WHEN fitted
  const auto fit = hikz::fit_allan_noise(hikz::allan_deviation(y, fs));
  // THEN the floor is found near tau* (on the octave grid: within a factor of two) and B is
  // sigma_min / 0.664 within the ~5 % scatter of an estimate with ~300 clusters, plus the
  // flatness of the curve over an octave (< 5 %): 15 %
  ASSERT_TRUE(fit.bias_instability && fit.bias_instability_tau_s);
  EXPECT_GT(*fit.bias_instability_tau_s, tau_min / 2.0);
  EXPECT_LT(*fit.bias_instability_tau_s, tau_min * 2.0);
  EXPECT_NEAR(*fit.bias_instability, sigma_min / 0.664, 0.15 * sigma_min / 0.664);
  // AND both power-law regions are read back within 10 %
  ASSERT_TRUE(fit.white_density && fit.rate_random_walk_density);
  EXPECT_NEAR(*fit.white_density, N, 0.10 * N);
  EXPECT_NEAR(*fit.rate_random_walk_density, K, 0.10 * K);
}

TEST(AllanDeviation, ANonPositiveRateIsACallersMistake) {
  const std::vector<double> y(10, 0.0);
  EXPECT_THROW(hikz::allan_deviation(y, 0.0), std::invalid_argument);
}
