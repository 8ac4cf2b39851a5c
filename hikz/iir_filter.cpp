#include "hikz/iir_filter.h"

#include <numbers>
#include <stdexcept>

namespace hikz {
namespace {

// Polynomial product in powers of z^-1 (both operands highest power of z first).
std::vector<double> convolve(const std::vector<double>& u, const std::vector<double>& v) {
  std::vector<double> w(u.size() + v.size() - 1, 0.0);
  for (std::size_t i = 0; i < u.size(); ++i)
    for (std::size_t j = 0; j < v.size(); ++j) w[i + j] += u[i] * v[j];
  return w;
}

double section_dc_gain(const SecondOrderSection& s) {
  const double den = 1.0 + s.a1 + s.a2;
  // A pole at z = 1 (an integrator) has no steady state for a constant input.
  if (den == 0.0) throw std::domain_error("IIR section has a pole at z = 1: no DC steady state");
  return (s.b0 + s.b1 + s.b2) / den;
}

}  // namespace

TransferFunction IirDesign::transfer_function() const {
  TransferFunction tf{{1.0}, {1.0}};
  for (const SecondOrderSection& s : sections) {
    tf.b = convolve(tf.b, {s.b0, s.b1, s.b2});
    tf.a = convolve(tf.a, {1.0, s.a1, s.a2});
  }
  // Odd orders carry a pole and a zero at the origin to fill the last section; they cancel as
  // a common factor z^-1, exactly zero in both tails. Dropping them gives scipy's ba length N+1.
  while (tf.b.size() > 1 && tf.a.size() > 1 && tf.b.back() == 0.0 && tf.a.back() == 0.0) {
    tf.b.pop_back();
    tf.a.pop_back();
  }
  return tf;
}

std::complex<double> IirDesign::response(double f_hz, double fs_hz) const {
  const std::complex<double> z_inv = std::polar(1.0, -2.0 * std::numbers::pi * f_hz / fs_hz);
  std::complex<double> h = 1.0;
  for (const SecondOrderSection& s : sections) {
    // Horner in z^-1 keeps the evaluation to two complex multiply-adds per polynomial.
    const std::complex<double> num = s.b0 + z_inv * (s.b1 + z_inv * s.b2);
    const std::complex<double> den = 1.0 + z_inv * (s.a1 + z_inv * s.a2);
    h *= num / den;
  }
  return h;
}

double IirDesign::dc_gain() const {
  double g = 1.0;
  for (const SecondOrderSection& s : sections) g *= section_dc_gain(s);
  return g;
}

IirFilter::IirFilter(const IirDesign& design)
    : sections_(design.sections), state_(design.sections.size(), {0.0, 0.0}) {}

double IirFilter::step(double x) {
  for (std::size_t i = 0; i < sections_.size(); ++i) {
    const SecondOrderSection& s = sections_[i];
    std::array<double, 2>& w = state_[i];
    // Transposed direct form II: two state words per section, and the section's output is
    // the next section's input. Cascaded biquads keep coefficient sensitivity low at any order.
    const double y = s.b0 * x + w[0];
    w[0] = s.b1 * x - s.a1 * y + w[1];
    w[1] = s.b2 * x - s.a2 * y;
    x = y;
  }
  return x;
}

void IirFilter::reset_to(double x) {
  for (std::size_t i = 0; i < sections_.size(); ++i) {
    const SecondOrderSection& s = sections_[i];
    // In steady state each section outputs its DC gain times its input; the state words are
    // then the fixed point of the update in step().
    const double y = section_dc_gain(s) * x;
    state_[i][1] = s.b2 * x - s.a2 * y;
    state_[i][0] = s.b1 * x - s.a1 * y + state_[i][1];
    x = y;
  }
}

void IirFilter::reset() {
  for (std::array<double, 2>& w : state_) w = {0.0, 0.0};
}

IirFilter3::IirFilter3(const IirDesign& design)
    : axes_{IirFilter(design), IirFilter(design), IirFilter(design)} {}

Vec3 IirFilter3::step(const Vec3& x) {
  return {axes_[0].step(x.x()), axes_[1].step(x.y()), axes_[2].step(x.z())};
}

void IirFilter3::reset_to(const Vec3& x) {
  for (int i = 0; i < 3; ++i) axes_[static_cast<std::size_t>(i)].reset_to(x[i]);
}

void IirFilter3::reset() {
  for (IirFilter& axis : axes_) axis.reset();
}

}  // namespace hikz
