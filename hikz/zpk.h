#pragma once
// Zeros, poles and gain of a filter, and the steps that turn an analog low-pass prototype into
// a digital cascade of sections: frequency scaling (low-pass or high-pass), the bilinear
// transform with pre-warping, and pairing into second-order sections. Each step follows the
// scipy.signal function of the same purpose (lp2lp_zpk, lp2hp_zpk, bilinear_zpk, zpk2sos) so
// that designs can be compared with scipy's coefficient by coefficient.
#include <complex>
#include <vector>

#include "hikz/iir_filter.h"

namespace hikz {

/// H(s) or H(z) = gain * prod(x - zeros) / prod(x - poles). Complex roots come in conjugate pairs.
struct ZerosPolesGain {
  std::vector<std::complex<double>> zeros;
  std::vector<std::complex<double>> poles;
  double gain = 1.0;
};

/// Analog angular frequency (rad/s) that the bilinear transform at sample_rate_hz maps onto
/// cutoff_hz: 2 fs tan(pi fc / fs).
double prewarped_cutoff_rad_s(double cutoff_hz, double sample_rate_hz);

/// Low-pass prototype (cutoff 1 rad/s) to a low-pass with cutoff cutoff_rad_s: s -> s / wc.
ZerosPolesGain lowpass_to_lowpass(const ZerosPolesGain& prototype, double cutoff_rad_s);
/// Low-pass prototype (cutoff 1 rad/s) to a high-pass with cutoff cutoff_rad_s: s -> wc / s.
ZerosPolesGain lowpass_to_highpass(const ZerosPolesGain& prototype, double cutoff_rad_s);
/// Analog to digital by s = 2 fs (z - 1) / (z + 1); zeros at infinity land on z = -1.
ZerosPolesGain bilinear_transform(const ZerosPolesGain& analog, double sample_rate_hz);

/// Digital zeros/poles/gain to sections, pairing as scipy.signal.zpk2sos(pairing='nearest'):
/// the poles closest to the unit circle go last, each with its nearest zeros; the gain goes
/// into the first section. Odd orders get a pole and a zero at the origin to fill a section.
IirDesign sections_from_zpk(const ZerosPolesGain& digital);

}  // namespace hikz
