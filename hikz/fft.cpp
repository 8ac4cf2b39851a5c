#include "hikz/fft.h"

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <utility>

namespace hikz {
namespace {

using cplx = std::complex<double>;

// In-place iterative radix-2 Cooley-Tukey; sign = -1 forward, +1 inverse (unscaled).
void radix2_in_place(std::vector<cplx>& a, int sign) {
  const std::size_t n = a.size();
  for (std::size_t i = 1, j = 0; i < n; ++i) {  // bit-reversal permutation
    std::size_t bit = n >> 1;
    for (; (j & bit) != 0; bit >>= 1) j ^= bit;
    j ^= bit;
    if (i < j) std::swap(a[i], a[j]);
  }
  for (std::size_t len = 2; len <= n; len <<= 1) {
    const std::size_t half = len / 2;
    // Twiddles from std::polar per index (not by repeated multiplication) so the rounding
    // error stays O(eps log N) rather than growing with the stage length.
    for (std::size_t k = 0; k < half; ++k) {
      const double angle = static_cast<double>(sign) * 2.0 * std::numbers::pi *
                           static_cast<double>(k) / static_cast<double>(len);
      const cplx w = std::polar(1.0, angle);
      for (std::size_t start = 0; start < n; start += len) {
        const cplx u = a[start + k];
        const cplx v = a[start + k + half] * w;
        a[start + k] = u + v;
        a[start + k + half] = u - v;
      }
    }
  }
}

// Bluestein: k n = (k^2 + n^2 - (k - n)^2) / 2 turns the DFT into a convolution with the chirp
// exp(i pi m^2 / N), done by radix-2 transforms of length >= 2N - 1.
std::vector<cplx> bluestein(std::span<const cplx> x, int sign) {
  const std::size_t n = x.size();
  const std::size_t m = next_power_of_two(2 * n - 1);
  std::vector<cplx> chirp(n);
  for (std::size_t k = 0; k < n; ++k) {
    // k^2 mod 2N keeps the angle small and exact for large k (k^2 would lose precision).
    const std::size_t k2 = (k * k) % (2 * n);
    const double angle = static_cast<double>(sign) * std::numbers::pi * static_cast<double>(k2) /
                         static_cast<double>(n);
    chirp[k] = std::polar(1.0, angle);
  }
  std::vector<cplx> a(m, cplx(0.0, 0.0)), b(m, cplx(0.0, 0.0));
  for (std::size_t k = 0; k < n; ++k) a[k] = x[k] * chirp[k];
  b[0] = std::conj(chirp[0]);
  for (std::size_t k = 1; k < n; ++k) b[k] = b[m - k] = std::conj(chirp[k]);
  radix2_in_place(a, -1);
  radix2_in_place(b, -1);
  for (std::size_t k = 0; k < m; ++k) a[k] *= b[k];
  radix2_in_place(a, +1);
  const double scale = 1.0 / static_cast<double>(m);
  std::vector<cplx> out(n);
  for (std::size_t k = 0; k < n; ++k) out[k] = a[k] * scale * chirp[k];
  return out;
}

std::vector<cplx> transform(std::span<const cplx> x, int sign) {
  if (x.empty()) return {};
  if (is_power_of_two(x.size())) {
    std::vector<cplx> a(x.begin(), x.end());
    radix2_in_place(a, sign);
    return a;
  }
  return bluestein(x, sign);
}

}  // namespace

std::size_t next_power_of_two(std::size_t n) {
  std::size_t p = 1;
  while (p < n) p <<= 1;
  return p;
}

std::vector<cplx> fft(std::span<const cplx> x) { return transform(x, -1); }

std::vector<cplx> ifft(std::span<const cplx> x) {
  std::vector<cplx> out = transform(x, +1);
  const double scale = out.empty() ? 1.0 : 1.0 / static_cast<double>(out.size());
  for (cplx& v : out) v *= scale;
  return out;
}

std::vector<cplx> fft_real(std::span<const double> x, std::size_t n_fft) {
  if (n_fft < x.size()) throw std::invalid_argument("fft_real: n_fft is shorter than the signal");
  std::vector<cplx> padded(n_fft, cplx(0.0, 0.0));
  for (std::size_t i = 0; i < x.size(); ++i) padded[i] = cplx(x[i], 0.0);
  return fft(padded);
}

}  // namespace hikz
