#include "hikz/fft.h"

#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <numbers>
#include <random>
#include <vector>

using namespace hikz;
using cplx = std::complex<double>;

namespace {
// Independent oracle: the O(N^2) definition of the DFT, in long double.
std::vector<cplx> naive_dft(const std::vector<cplx>& x) {
  const std::size_t n = x.size();
  std::vector<cplx> out(n);
  for (std::size_t k = 0; k < n; ++k) {
    std::complex<long double> acc(0.0L, 0.0L);
    for (std::size_t i = 0; i < n; ++i) {
      const long double angle = -2.0L * std::numbers::pi_v<long double> *
                                static_cast<long double>((k * i) % n) / static_cast<long double>(n);
      acc += std::complex<long double>(x[i].real(), x[i].imag()) *
             std::complex<long double>(std::cos(angle), std::sin(angle));
    }
    out[k] = cplx(static_cast<double>(acc.real()), static_cast<double>(acc.imag()));
  }
  return out;
}
}  // namespace

TEST(Fft, MatchesTheDefinitionForPowerOfTwoAndArbitraryLengths) {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> g(0.0, 1.0);
  for (std::size_t n : {1u, 2u, 3u, 5u, 8u, 12u, 17u, 64u, 97u, 100u, 256u, 500u, 1023u}) {
    std::vector<cplx> x(n);
    for (cplx& v : x) v = cplx(g(rng), g(rng));
    const std::vector<cplx> expected = naive_dft(x);
    const std::vector<cplx> got = fft(x);
    ASSERT_EQ(got.size(), n);
    double err = 0.0, norm = 0.0;
    for (std::size_t k = 0; k < n; ++k) {
      err = std::max(err, std::abs(got[k] - expected[k]));
      norm = std::max(norm, std::abs(expected[k]));
    }
    // GIVEN random data WHEN transformed THEN equal to the definition to rounding (eps log N)
    EXPECT_LT(err / norm, 1e-12) << "N = " << n;
  }
}

TEST(Fft, InverseUndoesForward) {
  std::mt19937_64 rng(11);
  std::normal_distribution<double> g(0.0, 1.0);
  for (std::size_t n : {7u, 128u, 2500u}) {
    std::vector<cplx> x(n);
    for (cplx& v : x) v = cplx(g(rng), g(rng));
    const std::vector<cplx> back = ifft(fft(x));
    for (std::size_t i = 0; i < n; ++i) EXPECT_LT(std::abs(back[i] - x[i]), 1e-12);
  }
}

TEST(Fft, RealInputZeroPaddedHasHermitianSymmetry) {
  const std::vector<double> x = {1.0, -2.0, 0.5, 3.0, 4.0};
  const std::vector<cplx> X = fft_real(x, 12);
  ASSERT_EQ(X.size(), 12u);
  EXPECT_NEAR(X[0].real(), 6.5, 1e-12);
  for (std::size_t k = 1; k < 12; ++k) EXPECT_LT(std::abs(X[k] - std::conj(X[12 - k])), 1e-12);
  EXPECT_THROW((void)fft_real(x, 4), std::invalid_argument);
}
