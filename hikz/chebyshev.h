#pragma once
// Chebyshev type I and II low/high-pass designs of any order (thesis 2.76-2.82).
//
// Analog prototype -> frequency transform -> bilinear transform with pre-warping, the same
// procedure as scipy.signal.cheby1 / cheby2 (digital, output='sos'), so coefficients can be
// compared with scipy's.
//
// Reading the thesis: in 2.76 C_N is the Chebyshev polynomial of order N (the text calls it
// "the order"). The printed 2.78, F = 1 - G, holds only for squared magnitudes with the
// frequency inverted, |F(w)|^2 = 1 - |G(ws/w)|^2; 2.79 with 2.80 is the correct type II
// magnitude and is what chebyshev2_analog_magnitude evaluates. 2.81 is garbled (3 numerator and
// 4 denominator terms for a 3rd order filter); 2.82 is the expanded b/a with q = b and k = -a[1..].
#include "hikz/iir_filter.h"

namespace hikz {

enum class FilterBand { kLowPass, kHighPass };

struct ChebyshevSettings {
  int order = 3;                  ///< filter order N (thesis: 3 for the magnetometer)
  double ripple_db = 0.5;         ///< type I: passband ripple; type II: stopband attenuation
  double cutoff_hz = 5.0;         ///< type I: passband edge; type II: stopband edge (scipy's Wn)
  double sample_rate_hz = 100.0;  ///< sampling rate of the signal
  FilterBand band = FilterBand::kLowPass;
};

/// Type I: equiripple passband (ripple_db), eq. 2.76-2.77.
IirDesign design_chebyshev1(const ChebyshevSettings& s);
/// Type II (inverse Chebyshev): equiripple stopband with ripple_db attenuation, eq. 2.78-2.80.
IirDesign design_chebyshev2(const ChebyshevSettings& s);

/// Analytic magnitude of the type I analog prototype, eq. 2.76: 1/sqrt(1 + eps^2 C_N^2(w/w0)).
double chebyshev1_analog_magnitude(int order, double ripple_db, double w_over_w0);
/// Analytic magnitude of the type II analog prototype, from eq. 2.79-2.80.
double chebyshev2_analog_magnitude(int order, double ripple_db, double w_over_ws);
/// Chebyshev polynomial of the first kind C_N(x), for any real x.
double chebyshev_polynomial(int order, double x);

}  // namespace hikz
