#pragma once
// Discrete Fourier transform of any length: iterative radix-2 for powers of two, Bluestein's
// chirp-z algorithm (built on the radix-2 transform) for every other length, so a spectrum never
// has to truncate or pad a record just to suit the transform.
#include <complex>
#include <span>
#include <vector>

namespace hikz {

/// Forward DFT, X[k] = sum_n x[n] exp(-2 pi i k n / N), no scaling. Any N >= 0.
std::vector<std::complex<double>> fft(std::span<const std::complex<double>> x);
/// Inverse DFT, x[n] = (1/N) sum_k X[k] exp(+2 pi i k n / N). Any N >= 0.
std::vector<std::complex<double>> ifft(std::span<const std::complex<double>> x);
/// Forward DFT of a real sequence zero-padded to n_fft >= x.size() points (all n_fft bins).
std::vector<std::complex<double>> fft_real(std::span<const double> x, std::size_t n_fft);

/// True if n is a power of two (n >= 1).
constexpr bool is_power_of_two(std::size_t n) { return n != 0 && (n & (n - 1)) == 0; }
/// Smallest power of two >= n (1 for n == 0).
std::size_t next_power_of_two(std::size_t n);

}  // namespace hikz
