#pragma once
// Digital IIR filters as reusable building blocks (thesis 2.71, 2.82).
//
// A design is a cascade of second-order sections (numerically safe at any order); the same
// design can be expanded to one transfer function b(z)/a(z) for comparison with reference
// coefficients (scipy.signal's ba form) and with the thesis's difference equation (2.82).
#include <array>
#include <complex>
#include <vector>

#include "hikz/types.h"

namespace hikz {

/// One biquad: y = (b0 + b1 z^-1 + b2 z^-2) / (1 + a1 z^-1 + a2 z^-2) x. A first-order
/// section has b2 = a2 = 0.
struct SecondOrderSection {
  double b0 = 1, b1 = 0, b2 = 0;
  double a1 = 0, a2 = 0;
};

/// Transfer function in scipy's "ba" form: b and a, highest power of z first, a[0] == 1.
struct TransferFunction {
  std::vector<double> b;
  std::vector<double> a;
};

/// A filter design: sections in cascade (designed from an analog prototype by the bilinear
/// transform) plus the overall gain folded into the first section.
struct IirDesign {
  std::vector<SecondOrderSection> sections;
  /// Expand to one b/a pair (for tests against reference designs and for eq. 2.82).
  TransferFunction transfer_function() const;
  /// Complex frequency response at f_hz for the sample rate fs_hz.
  std::complex<double> response(double f_hz, double fs_hz) const;
  /// Gain for a constant input, H(z = 1).
  double dc_gain() const;
};

/// Runs a design sample by sample (transposed direct form II per section). One scalar channel;
/// use one instance per axis. Allocation happens only at construction.
class IirFilter {
 public:
  IirFilter() = default;
  explicit IirFilter(const IirDesign& design);
  double step(double x);
  /// Sets the internal state to the steady state for a constant input x (no start-up transient).
  void reset_to(double x);
  void reset();

 private:
  std::vector<SecondOrderSection> sections_;
  std::vector<std::array<double, 2>> state_;
};

/// The same design run on the three axes of a vector (e.g. the magnetometer's m_b, eq. 2.82 is
/// applied "to each axis").
class IirFilter3 {
 public:
  IirFilter3() = default;
  explicit IirFilter3(const IirDesign& design);
  Vec3 step(const Vec3& x);
  void reset_to(const Vec3& x);
  void reset();

 private:
  std::array<IirFilter, 3> axes_;
};

}  // namespace hikz
