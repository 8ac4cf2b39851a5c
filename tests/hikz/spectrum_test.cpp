#include "hikz/spectrum.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <vector>

using namespace hikz;

namespace {
constexpr double kFs = 500.0;  // MPU-9250 accel rate in the thesis (2 ms)
constexpr Window kWindows[] = {Window::kRectangular, Window::kHann, Window::kHamming,
                               Window::kBlackman};

std::vector<double> sine(double f_hz, double amplitude, double seconds, double phase = 0.3,
                         double offset = 0.0) {
  const auto n = static_cast<std::size_t>(std::lround(seconds * kFs));
  std::vector<double> x(n);
  for (std::size_t i = 0; i < n; ++i)
    x[i] =
        offset +
        amplitude * std::sin(2.0 * std::numbers::pi * f_hz * static_cast<double>(i) / kFs + phase);
  return x;
}

double integral(const PowerSpectrum& ps, double f_lo, double f_hi) {
  double sum = 0.0;
  for (std::size_t k = 0; k < ps.psd.size(); ++k)
    if (ps.frequency_hz[k] >= f_lo && ps.frequency_hz[k] <= f_hi)
      sum += ps.psd[k] * ps.resolution_hz;
  return sum;
}
}  // namespace

TEST(Spectrum, RectangularPeriodogramSatisfiesParseval) {
  // GIVEN any record WHEN its rectangular one-sided PSD is summed THEN the mean square comes back
  std::mt19937_64 rng(1);
  std::normal_distribution<double> g(0.0, 2.0);
  for (std::size_t n : {999u, 1024u}) {
    std::vector<double> x(n);
    for (double& v : x) v = g(rng);
    double mean = 0.0, ms = 0.0;
    for (double v : x) mean += v / static_cast<double>(n);
    for (double v : x) ms += (v - mean) * (v - mean) / static_cast<double>(n);
    for (int pad : {1, 3}) {
      const PowerSpectrum ps = power_spectrum(x, kFs, {Window::kRectangular, Detrend::kMean, pad});
      EXPECT_EQ(ps.psd.size(), n * static_cast<std::size_t>(pad) / 2 + 1);
      EXPECT_NEAR(integral(ps, 0.0, kFs), ms, 1e-9 * ms) << n << " pad " << pad;
    }
  }
}

TEST(Spectrum, WhiteNoiseDensityIsTheSameForEveryWindow) {
  // GIVEN white noise of variance s^2 WHEN its PSD is averaged over all bins THEN 2 s^2 / fs
  // (one-sided), whatever the window: the sum w^2 normalisation is what makes that true.
  // 64 records of 2048 samples average out the chi-square scatter of each bin to < 1 %.
  const double sigma = 3e-3;
  const double expected = 2.0 * sigma * sigma / kFs;
  std::mt19937_64 rng(2);
  std::normal_distribution<double> g(0.0, sigma);
  for (Window w : kWindows) {
    double sum = 0.0;
    std::size_t count = 0;
    for (int r = 0; r < 64; ++r) {
      std::vector<double> x(2048);
      for (double& v : x) v = g(rng);
      const PowerSpectrum ps = power_spectrum(x, kFs, {w, Detrend::kNone, 1});
      for (std::size_t k = 1; k + 1 < ps.psd.size(); ++k, ++count) sum += ps.psd[k];
    }
    EXPECT_NEAR(sum / static_cast<double>(count) / expected, 1.0, 0.01);
  }
}

TEST(Spectrum, SinePowerIsHalfTheSquaredAmplitudeAndSitsAtItsFrequency) {
  const double amplitude = 0.7;
  for (Window w : kWindows) {
    // 256 whole cycles in 2048 samples: the tone sits on a bin, where the cosine-sum windows
    // leak nothing outside their main lobe; the DC offset is removed by the detrend.
    const std::vector<double> x = sine(62.5, amplitude, 4.096, 0.3, 1.5);
    const PowerSpectrum ps = power_spectrum(x, kFs, {w, Detrend::kMean, 1});
    EXPECT_NEAR(ps.frequency_hz[1], ps.resolution_hz, 1e-15);
    EXPECT_NEAR(ps.frequency_hz.back(), kFs / 2.0, 1e-9);
    // Power = A^2/2, spread over the main lobe (<= +-3 bins): integrate +-8 bins around the tone.
    EXPECT_NEAR(integral(ps, 60.5, 64.5), amplitude * amplitude / 2.0, 1e-9) << static_cast<int>(w);
    EXPECT_LT(integral(ps, 0.0, 1.0), 1e-12);
  }
}

TEST(Spectrum, WindowsHaveTheirTextbookEquivalentNoiseBandwidth) {
  // ENBW in bins: rectangular 1, Hann 1.5, Hamming 1.363, Blackman 1.727 (Harris 1978, table 1).
  const double expected[] = {1.0, 1.5, 1.3628, 1.7268};
  const std::vector<double> x = sine(10.0, 1.0, 2.0);
  for (std::size_t i = 0; i < 4; ++i) {
    const PowerSpectrum ps = power_spectrum(x, kFs, {kWindows[i], Detrend::kMean, 1});
    EXPECT_NEAR(ps.enbw_hz / ps.resolution_hz, expected[i], 1e-3);
  }
}

TEST(DominantFrequency, FindsACleanSineWithin0p05PercentOverFiveSecondsAt500Hz) {
  // The thesis's shaking-table frequencies (Table 4.3) plus off-grid values: 5 s at 500 Hz gives
  // 0.2 Hz bins, so 0.05 % of 4.87 Hz is 1/80 of a bin.
  for (double f : {4.87, 6.25, 6.94, 7.81, 8.92, 3.17, 23.456, 99.99}) {
    const std::vector<double> x = sine(f, 2.0, 5.0, 1.1, 0.2);
    for (Window w : kWindows) {
      DominantFrequencySettings s;
      s.spectrum.window = w;
      const DominantFrequency d = dominant_frequency(x, kFs, s);
      ASSERT_TRUE(d.found);
      EXPECT_LT(std::abs(d.frequency_hz - f) / f, 5e-4) << f << " window " << static_cast<int>(w);
      EXPECT_NEAR(d.amplitude, 2.0, 0.02);
    }
    // Hann + DTFT refinement: only the image leakage remains, far below the requirement.
    EXPECT_LT(std::abs(dominant_frequency(x, kFs).frequency_hz - f) / f, 1e-5) << f;
  }
}

TEST(DominantFrequency, FewCyclesAreLimitedByTheLeakageOfTheNegativeFrequencyImage) {
  // 1.03 Hz over 5 s is ~5 cycles: the image at -f is only 10 bins away. Rectangular sidelobes
  // fall as 1/k there (a 0.25 % error, measured), Hann's as 1/k^3, which keeps it within 0.05 %.
  const std::vector<double> x = sine(1.03, 1.0, 5.0, 1.1);
  EXPECT_LT(std::abs(dominant_frequency(x, kFs).frequency_hz - 1.03) / 1.03, 5e-4);
  DominantFrequencySettings s;
  s.spectrum.window = Window::kBlackman;
  EXPECT_LT(std::abs(dominant_frequency(x, kFs, s).frequency_hz - 1.03) / 1.03, 5e-4);
}

TEST(DominantFrequency, QuadraticLogInterpolationAloneIsWithinAFewHundredthsOfABin) {
  for (double f : {4.87, 6.25, 6.94, 7.81, 8.92}) {
    const std::vector<double> x = sine(f, 1.0, 5.0);
    DominantFrequencySettings s;
    s.refinement = PeakRefinement::kQuadraticLog;
    const DominantFrequency d = dominant_frequency(x, kFs, s);
    EXPECT_LT(std::abs(d.frequency_hz - f), 0.05 * 0.2) << f;
    s.refinement = PeakRefinement::kNone;
    EXPECT_LE(std::abs(dominant_frequency(x, kFs, s).frequency_hz - f), 0.1 + 1e-12) << f;
  }
}

TEST(DominantFrequency, SearchRangeExcludesAStrongerToneOutsideIt) {
  std::vector<double> x = sine(2.0, 5.0, 5.0);
  const std::vector<double> weak = sine(7.81, 1.0, 5.0, 0.0);
  for (std::size_t i = 0; i < x.size(); ++i) x[i] += weak[i];
  EXPECT_NEAR(dominant_frequency(x, kFs).frequency_hz, 2.0, 1e-3);
  DominantFrequencySettings s;
  s.min_hz = 4.0;
  s.max_hz = 20.0;
  const DominantFrequency d = dominant_frequency(x, kFs, s);
  EXPECT_NEAR(d.frequency_hz, 7.81, 7.81 * 5e-4);
  s.min_hz = 300.0;  // above Nyquist: nothing to find
  s.max_hz = 400.0;
  EXPECT_FALSE(dominant_frequency(x, kFs, s).found);
}

TEST(DominantFrequency, ZeroPaddingKeepsTheEstimate) {
  const std::vector<double> x = sine(6.94, 1.0, 5.0);
  DominantFrequencySettings s;
  s.spectrum.zero_pad_factor = 4;
  s.refinement = PeakRefinement::kQuadraticLog;
  EXPECT_NEAR(dominant_frequency(x, kFs, s).frequency_hz, 6.94, 6.94 * 5e-4);
}

TEST(Spectrum, RejectsRecordsThatCannotHaveASpectrum) {
  const std::vector<double> one = {1.0};
  const std::vector<double> two = {1.0, 2.0};
  EXPECT_THROW((void)power_spectrum(one, kFs), std::invalid_argument);
  EXPECT_THROW((void)power_spectrum(two, 0.0), std::invalid_argument);
  EXPECT_THROW((void)power_spectrum(two, kFs, {Window::kHann, Detrend::kMean, 0}),
               std::invalid_argument);
  const std::vector<double> zeros(100, 0.0);
  EXPECT_FALSE(dominant_frequency(zeros, kFs).found);
}
