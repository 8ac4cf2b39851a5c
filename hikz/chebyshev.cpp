#include "hikz/chebyshev.h"

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

#include "hikz/zpk.h"

namespace hikz {
namespace {

using Complex = std::complex<double>;

void require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("Chebyshev design: " + what);
}

void check_settings(const ChebyshevSettings& s) {
  require(s.order >= 1, "order must be at least 1");
  require(std::isfinite(s.ripple_db) && s.ripple_db > 0.0, "ripple_db must be positive");
  require(std::isfinite(s.sample_rate_hz) && s.sample_rate_hz > 0.0,
          "sample_rate_hz must be positive");
  require(s.cutoff_hz > 0.0 && s.cutoff_hz < 0.5 * s.sample_rate_hz,
          "cutoff_hz must lie strictly between 0 and the Nyquist frequency");
}

// The odd integers -N+1, -N+3, ..., N-1 that place the prototype roots symmetrically.
std::vector<int> symmetric_indices(int order) {
  std::vector<int> m;
  for (int k = -order + 1; k < order; k += 2) m.push_back(k);
  return m;
}

// Type I prototype (scipy cheb1ap): all-pole, passband edge at 1 rad/s where the gain first
// falls to -ripple_db. Poles on an ellipse: p = -sinh(mu + j theta), mu = asinh(1/eps)/N.
ZerosPolesGain chebyshev1_prototype(int order, double ripple_db) {
  const double eps = std::sqrt(std::pow(10.0, 0.1 * ripple_db) - 1.0);  // thesis eq. 2.77
  const double mu = std::asinh(1.0 / eps) / order;
  ZerosPolesGain zpk;
  for (int m : symmetric_indices(order)) {
    const double theta = std::numbers::pi * m / (2.0 * order);
    zpk.poles.push_back(-std::sinh(Complex(mu, theta)));
  }
  Complex k = 1.0;
  for (const Complex& p : zpk.poles) k *= -p;  // H(0) = 1 ...
  zpk.gain = k.real();
  // ... except that even orders start the passband at the bottom of a ripple: C_N(0) = +-1 in
  // eq. 2.76 gives H(0) = 1/sqrt(1 + eps^2).
  if (order % 2 == 0) zpk.gain /= std::sqrt(1.0 + eps * eps);
  return zpk;
}

// Type II prototype (scipy cheb2ap): stopband edge at 1 rad/s where the gain first reaches
// -ripple_db. Zeros on the imaginary axis at the poles of C_N(1/w); poles are the inverses of a
// type I ellipse.
ZerosPolesGain chebyshev2_prototype(int order, double attenuation_db) {
  const double eps = 1.0 / std::sqrt(std::pow(10.0, 0.1 * attenuation_db) - 1.0);  // eq. 2.80
  const double mu = std::asinh(1.0 / eps) / order;
  ZerosPolesGain zpk;
  for (int m : symmetric_indices(order)) {
    if (m == 0) continue;  // odd orders: that zero is at infinity
    zpk.zeros.emplace_back(0.0, 1.0 / std::sin(m * std::numbers::pi / (2.0 * order)));
  }
  for (int m : symmetric_indices(order)) {
    const Complex butterworth = -std::exp(Complex(0.0, std::numbers::pi * m / (2.0 * order)));
    const Complex warped(std::sinh(mu) * butterworth.real(), std::cosh(mu) * butterworth.imag());
    zpk.poles.push_back(1.0 / warped);
  }
  Complex num = 1.0, den = 1.0;
  for (const Complex& p : zpk.poles) num *= -p;
  for (const Complex& z : zpk.zeros) den *= -z;
  zpk.gain = (num / den).real();  // H(0) = 1
  return zpk;
}

IirDesign digitise(const ZerosPolesGain& prototype, const ChebyshevSettings& s) {
  const double wc = prewarped_cutoff_rad_s(s.cutoff_hz, s.sample_rate_hz);
  const ZerosPolesGain analog = s.band == FilterBand::kLowPass
                                    ? lowpass_to_lowpass(prototype, wc)
                                    : lowpass_to_highpass(prototype, wc);
  return sections_from_zpk(bilinear_transform(analog, s.sample_rate_hz));
}

}  // namespace

IirDesign design_chebyshev1(const ChebyshevSettings& s) {
  check_settings(s);
  return digitise(chebyshev1_prototype(s.order, s.ripple_db), s);
}

IirDesign design_chebyshev2(const ChebyshevSettings& s) {
  check_settings(s);
  return digitise(chebyshev2_prototype(s.order, s.ripple_db), s);
}

double chebyshev_polynomial(int order, double x) {
  require(order >= 0, "polynomial order must be non-negative");
  const double n = order;
  if (std::abs(x) <= 1.0) return std::cos(n * std::acos(x));
  // Outside [-1, 1], C_N grows like cosh; C_N(-x) = (-1)^N C_N(x).
  const double magnitude = std::cosh(n * std::acosh(std::abs(x)));
  return (x < 0.0 && order % 2 == 1) ? -magnitude : magnitude;
}

double chebyshev1_analog_magnitude(int order, double ripple_db, double w_over_w0) {
  const double eps = std::sqrt(std::pow(10.0, 0.1 * ripple_db) - 1.0);  // thesis eq. 2.77
  const double c = chebyshev_polynomial(order, w_over_w0);
  return 1.0 / std::sqrt(1.0 + eps * eps * c * c);  // thesis eq. 2.76
}

double chebyshev2_analog_magnitude(int order, double ripple_db, double w_over_ws) {
  const double eps = 1.0 / std::sqrt(std::pow(10.0, 0.1 * ripple_db) - 1.0);  // eq. 2.80
  if (w_over_ws == 0.0) return 1.0;  // C_N(ws/w) -> infinity at DC
  const double ec = eps * chebyshev_polynomial(order, 1.0 / w_over_ws);
  // Eq. 2.79, sqrt(e^2 C^2 / (1 + e^2 C^2)), divided through by e^2 C^2 so that it stays finite
  // when C_N overflows near DC and is exactly 0 at the zeros of C_N.
  return 1.0 / std::sqrt(1.0 + 1.0 / (ec * ec));
}

}  // namespace hikz
