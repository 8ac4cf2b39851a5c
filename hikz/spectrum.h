#pragma once
// Windowed power spectrum of a uniformly sampled real signal and a dominant-frequency estimator
// (thesis 3.4, fig. 3.7: "dominant frequency from the power spectrum").
//
// The PSD is the modified periodogram, one-sided, in units^2/Hz:
//   P[k] = c_k |sum_n w[n] x[n] e^{-2 pi i k n / M}|^2 / (fs sum_n w[n]^2),
// c_k = 2 except at DC and at Nyquist (M even), where c_k = 1; M = zero_pad_factor * N. Dividing
// by sum w^2 (not (sum w)^2) makes the PSD of white noise independent of the window, and
// sum_k P[k] df equals the windowed mean square (Parseval), the same scaling as
// scipy.signal.periodogram(scaling='density').
#include <limits>
#include <span>
#include <vector>

namespace hikz {

/// Data windows. Periodic ("DFT-even") forms, as for spectral analysis (scipy's fftbins=True).
enum class Window { kRectangular, kHann, kHamming, kBlackman };

/// What is subtracted from the record before it is windowed.
enum class Detrend { kNone, kMean };

/// How the peak bin is refined into a frequency.
enum class PeakRefinement {
  kNone,          ///< centre of the largest bin
  kQuadraticLog,  ///< parabola through the log magnitudes of the peak bin and its neighbours
  kDtftMaximum,   ///< kQuadraticLog, then golden-section search of |DTFT| within half a bin
};

struct SpectrumSettings {
  Window window = Window::kHann;     ///< Hann: -31 dB sidelobes, good for one dominant tone
  Detrend detrend = Detrend::kMean;  ///< a DC offset would otherwise leak into the lowest bins
  int zero_pad_factor = 1;           ///< FFT length M = factor * N (any M: Bluestein)
};

struct DominantFrequencySettings {
  SpectrumSettings spectrum;
  double min_hz = 0.0;  ///< search range; DC (bin 0) is never a candidate
  double max_hz = std::numeric_limits<double>::infinity();  ///< clipped to Nyquist
  PeakRefinement refinement = PeakRefinement::kDtftMaximum;
};

struct PowerSpectrum {
  double sample_rate_hz = 0.0;
  double resolution_hz = 0.0;  ///< bin spacing fs / M
  double enbw_hz = 0.0;        ///< equivalent noise bandwidth of the window, fs sum w^2 / (sum w)^2
  std::vector<double> frequency_hz;  ///< M/2 + 1 bins, 0 .. fs/2
  std::vector<double> psd;           ///< one-sided power spectral density, units^2/Hz
};

struct DominantFrequency {
  bool found = false;             ///< false if the range holds no bin or the signal is all zero
  double frequency_hz = 0.0;      ///< refined estimate
  double bin_frequency_hz = 0.0;  ///< centre of the largest bin (before refinement)
  double amplitude = 0.0;         ///< sine amplitude at frequency_hz, 2 |X_w(f)| / sum w (units)
};

/// Window coefficients w[0..n-1].
std::vector<double> make_window(Window window, std::size_t n);

/// Modified periodogram of x sampled at fs_hz. Requires x.size() >= 2, fs_hz > 0.
PowerSpectrum power_spectrum(std::span<const double> x, double fs_hz,
                             const SpectrumSettings& s = {});

/// Largest spectral peak within [min_hz, max_hz], refined between bins. For a clean sine that
/// spans many cycles, kDtftMaximum is limited only by the leakage of the negative-frequency image.
DominantFrequency dominant_frequency(std::span<const double> x, double fs_hz,
                                     const DominantFrequencySettings& s = {});

}  // namespace hikz
