#include "hikz/zpk.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

namespace hikz {
namespace {

using Complex = std::complex<double>;
using Roots = std::vector<Complex>;

Complex product_of_negated(const Roots& roots, Complex offset = 0.0) {
  Complex prod = 1.0;
  for (const Complex& r : roots) prod *= offset - r;
  return prod;
}

std::ptrdiff_t relative_degree(const ZerosPolesGain& zpk) {
  const auto degree = static_cast<std::ptrdiff_t>(zpk.poles.size()) -
                      static_cast<std::ptrdiff_t>(zpk.zeros.size());
  if (degree < 0) throw std::invalid_argument("improper transfer function: more zeros than poles");
  return degree;
}

// One element per conjugate pair (the one with positive imaginary part), then the real roots,
// each group sorted by real part: scipy's _cplxreal, whose order decides which of two equally
// good candidates the pairing below picks.
Roots complex_then_real(Roots roots) {
  const double tol = 100.0 * std::numeric_limits<double>::epsilon();
  std::stable_sort(roots.begin(), roots.end(), [](const Complex& l, const Complex& r) {
    return l.real() != r.real() ? l.real() < r.real() : std::abs(l.imag()) < std::abs(r.imag());
  });
  Roots upper, lower, real;
  for (const Complex& r : roots) {
    if (std::abs(r.imag()) <= tol * std::abs(r))
      real.emplace_back(r.real(), 0.0);
    else
      (r.imag() > 0 ? upper : lower).push_back(r);
  }
  if (upper.size() != lower.size()) throw std::invalid_argument("complex root without conjugate");
  Roots out;
  for (std::size_t i = 0; i < upper.size(); ++i) {
    if (std::abs(upper[i] - std::conj(lower[i])) > tol * std::abs(lower[i]))
      throw std::invalid_argument("complex root without conjugate");
    out.push_back((upper[i] + std::conj(lower[i])) / 2.0);
  }
  out.insert(out.end(), real.begin(), real.end());
  return out;
}

bool is_real(const Complex& r) { return r.imag() == 0.0; }
bool is_real_root(const Complex& r) { return is_real(r); }

// Index of the root closest to the unit circle: the one that shapes the response most and whose
// section is placed last, where it sees the signal already attenuated by the others.
std::size_t closest_to_unit_circle(const Roots& roots, bool (*keep)(const Complex&) = nullptr) {
  std::size_t best = roots.size();
  double best_distance = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < roots.size(); ++i) {
    if (keep != nullptr && !keep(roots[i])) continue;
    const double d = std::abs(1.0 - std::abs(roots[i]));
    if (d < best_distance) {
      best_distance = d;
      best = i;
    }
  }
  return best;
}

enum class RootKind { kAny, kReal, kComplex };

std::size_t nearest(const Roots& roots, const Complex& to, RootKind kind) {
  std::size_t best = roots.size();
  double best_distance = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < roots.size(); ++i) {
    if ((kind == RootKind::kReal && !is_real(roots[i])) ||
        (kind == RootKind::kComplex && is_real(roots[i])))
      continue;
    const double d = std::abs(roots[i] - to);
    if (d < best_distance) {
      best_distance = d;
      best = i;
    }
  }
  if (best == roots.size()) throw std::logic_error("pairing found no candidate root");
  return best;
}

Complex take(Roots& roots, std::size_t index) {
  const Complex r = roots[index];
  roots.erase(roots.begin() + static_cast<std::ptrdiff_t>(index));
  return r;
}

// Coefficients of (1 - r1 z^-1)(1 - r2 z^-1) for a conjugate or a real pair.
std::array<double, 3> quadratic(const Complex& r1, const Complex& r2) {
  return {1.0, (-r1 - r2).real(), (r1 * r2).real()};
}

SecondOrderSection make_section(const Complex& z1, const Complex& z2, const Complex& p1,
                                const Complex& p2) {
  const auto b = quadratic(z1, z2);
  const auto a = quadratic(p1, p2);
  return {b[0], b[1], b[2], a[1], a[2]};
}

}  // namespace

double prewarped_cutoff_rad_s(double cutoff_hz, double sample_rate_hz) {
  // The bilinear transform maps analog w to digital 2 atan(w / 2fs); pre-warping puts the
  // analog cutoff where that map lands exactly on cutoff_hz.
  return 2.0 * sample_rate_hz * std::tan(std::numbers::pi * cutoff_hz / sample_rate_hz);
}

ZerosPolesGain lowpass_to_lowpass(const ZerosPolesGain& prototype, double cutoff_rad_s) {
  const std::ptrdiff_t degree = relative_degree(prototype);
  ZerosPolesGain out = prototype;
  for (Complex& z : out.zeros) z *= cutoff_rad_s;
  for (Complex& p : out.poles) p *= cutoff_rad_s;
  // Each pole's factor 1/(s - p) scales by 1/wc more than each zero's: restore the gain.
  out.gain *= std::pow(cutoff_rad_s, static_cast<double>(degree));
  return out;
}

ZerosPolesGain lowpass_to_highpass(const ZerosPolesGain& prototype, double cutoff_rad_s) {
  const std::ptrdiff_t degree = relative_degree(prototype);
  ZerosPolesGain out;
  for (const Complex& z : prototype.zeros) out.zeros.push_back(cutoff_rad_s / z);
  for (const Complex& p : prototype.poles) out.poles.push_back(cutoff_rad_s / p);
  // Zeros at infinity of the low-pass become zeros at the origin.
  out.zeros.insert(out.zeros.end(), static_cast<std::size_t>(degree), Complex(0.0));
  // s -> wc/s turns (s - r) into -(r/s)(s - wc/r): cancel the prod(-r) factors.
  out.gain = prototype.gain *
             (product_of_negated(prototype.zeros) / product_of_negated(prototype.poles)).real();
  return out;
}

ZerosPolesGain bilinear_transform(const ZerosPolesGain& analog, double sample_rate_hz) {
  const std::ptrdiff_t degree = relative_degree(analog);
  const double fs2 = 2.0 * sample_rate_hz;
  ZerosPolesGain out;
  for (const Complex& z : analog.zeros) out.zeros.push_back((fs2 + z) / (fs2 - z));
  for (const Complex& p : analog.poles) out.poles.push_back((fs2 + p) / (fs2 - p));
  out.zeros.insert(out.zeros.end(), static_cast<std::size_t>(degree), Complex(-1.0));
  // Substituting s = fs2 (z-1)/(z+1) turns (s - r) into (fs2 - r)(z - z_r)/(z + 1).
  out.gain = analog.gain * (product_of_negated(analog.zeros, fs2) /
                            product_of_negated(analog.poles, fs2))
                               .real();
  return out;
}

IirDesign sections_from_zpk(const ZerosPolesGain& digital) {
  Roots z = digital.zeros, p = digital.poles;
  if (z.empty() && p.empty()) return IirDesign{{SecondOrderSection{digital.gain, 0, 0, 0, 0}}};
  // Equal numbers of zeros and poles, and an even count: fill with roots at the origin.
  const std::size_t n = std::max(z.size(), p.size());
  z.resize(n, Complex(0.0));
  p.resize(n, Complex(0.0));
  if (n % 2 == 1) {
    z.emplace_back(0.0);
    p.emplace_back(0.0);
  }
  const std::size_t n_sections = (n + 1) / 2;
  z = complex_then_real(z);
  p = complex_then_real(p);

  IirDesign design;
  design.sections.resize(n_sections);
  const auto count_real = [](const Roots& r) {
    return std::count_if(r.begin(), r.end(), is_real_root);
  };
  for (std::size_t si = n_sections; si-- > 0;) {
    const Complex p1 = take(p, closest_to_unit_circle(p));
    if (is_real(p1) && count_real(p) == 0) {
      // The last real pole: pair it with the nearest real zero, plus a root pair at the origin.
      const Complex z1 = take(z, nearest(z, p1, RootKind::kReal));
      design.sections[si] = make_section(z1, 0.0, p1, 0.0);
    } else if (p.size() + 1 == z.size() && !is_real(p1) && count_real(p) == 1 &&
               count_real(z) == 1) {
      // One real pole and one real zero remain for a final section: this complex pole must
      // take a complex zero pair, whatever is nearest.
      const Complex z1 = take(z, nearest(z, p1, RootKind::kComplex));
      design.sections[si] = make_section(z1, std::conj(z1), p1, std::conj(p1));
    } else {
      const Complex p2 = is_real(p1) ? take(p, closest_to_unit_circle(p, is_real_root))
                                     : std::conj(p1);
      const Complex z1 = take(z, nearest(z, p1, RootKind::kAny));
      const Complex z2 = is_real(z1) ? take(z, nearest(z, p1, RootKind::kReal)) : std::conj(z1);
      design.sections[si] = make_section(z1, z2, p1, p2);
    }
    if (si == 0) {  // scipy keeps the overall gain in the first section's numerator
      design.sections[si].b0 *= digital.gain;
      design.sections[si].b1 *= digital.gain;
      design.sections[si].b2 *= digital.gain;
    }
  }
  return design;
}

}  // namespace hikz
