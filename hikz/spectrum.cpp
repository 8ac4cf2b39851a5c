#include "hikz/spectrum.h"

#include <algorithm>
#include <cmath>
#include <complex>
#include <numbers>
#include <stdexcept>

#include "hikz/fft.h"

namespace hikz {
namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;

std::vector<double> prepared(std::span<const double> x, const SpectrumSettings& s) {
  std::vector<double> y(x.begin(), x.end());
  if (s.detrend == Detrend::kMean && !y.empty()) {
    double mean = 0.0;
    for (double v : y) mean += v;
    mean /= static_cast<double>(y.size());
    for (double& v : y) v -= mean;
  }
  const std::vector<double> w = make_window(s.window, y.size());
  for (std::size_t i = 0; i < y.size(); ++i) y[i] *= w[i];
  return y;
}

void check_inputs(std::span<const double> x, double fs_hz, const SpectrumSettings& s) {
  if (x.size() < 2) throw std::invalid_argument("power spectrum: need at least 2 samples");
  if (!(fs_hz > 0.0) || !std::isfinite(fs_hz))
    throw std::invalid_argument("power spectrum: sample rate must be positive and finite");
  if (s.zero_pad_factor < 1)
    throw std::invalid_argument("power spectrum: zero_pad_factor must be >= 1");
}

// |DTFT| of the already windowed record at f_hz.
double dtft_magnitude(const std::vector<double>& xw, double f_hz, double fs_hz) {
  std::complex<double> acc(0.0, 0.0);
  const double step = -kTwoPi * f_hz / fs_hz;
  for (std::size_t n = 0; n < xw.size(); ++n)
    acc += xw[n] * std::polar(1.0, step * static_cast<double>(n));
  return std::abs(acc);
}

// Golden-section search for the maximum of a unimodal function on [lo, hi].
template <typename F>
double golden_section_maximum(F f, double lo, double hi, double tolerance) {
  const double inv_phi = (std::sqrt(5.0) - 1.0) / 2.0;
  double a = lo, b = hi;
  double c = b - inv_phi * (b - a), d = a + inv_phi * (b - a);
  double fc = f(c), fd = f(d);
  for (int it = 0; it < 200 && (b - a) > tolerance; ++it) {
    if (fc > fd) {
      b = d;
      d = c;
      fd = fc;
      c = b - inv_phi * (b - a);
      fc = f(c);
    } else {
      a = c;
      c = d;
      fc = fd;
      d = a + inv_phi * (b - a);
      fd = f(d);
    }
  }
  return 0.5 * (a + b);
}

}  // namespace

std::vector<double> make_window(Window window, std::size_t n) {
  std::vector<double> w(n, 1.0);
  if (window == Window::kRectangular || n < 2) return w;
  for (std::size_t i = 0; i < n; ++i) {
    // Periodic window: the phase runs over N (not N-1) so that the DFT of w has exactly the
    // textbook sidelobe structure on the bin grid.
    const double phase = kTwoPi * static_cast<double>(i) / static_cast<double>(n);
    switch (window) {
      case Window::kHann:
        w[i] = 0.5 - 0.5 * std::cos(phase);
        break;
      case Window::kHamming:
        w[i] = 0.54 - 0.46 * std::cos(phase);
        break;
      case Window::kBlackman:
        w[i] = 0.42 - 0.5 * std::cos(phase) + 0.08 * std::cos(2.0 * phase);
        break;
      case Window::kRectangular:
        break;
    }
  }
  return w;
}

PowerSpectrum power_spectrum(std::span<const double> x, double fs_hz, const SpectrumSettings& s) {
  check_inputs(x, fs_hz, s);
  const std::size_t n = x.size();
  const std::size_t m = n * static_cast<std::size_t>(s.zero_pad_factor);
  const std::vector<double> w = make_window(s.window, n);
  double sum_w = 0.0, sum_w2 = 0.0;
  for (double v : w) {
    sum_w += v;
    sum_w2 += v * v;
  }
  const std::vector<std::complex<double>> spectrum = fft_real(prepared(x, s), m);

  PowerSpectrum out;
  out.sample_rate_hz = fs_hz;
  out.resolution_hz = fs_hz / static_cast<double>(m);
  out.enbw_hz = fs_hz * sum_w2 / (sum_w * sum_w);
  const std::size_t bins = m / 2 + 1;
  out.frequency_hz.resize(bins);
  out.psd.resize(bins);
  const double scale = 1.0 / (fs_hz * sum_w2);
  for (std::size_t k = 0; k < bins; ++k) {
    // One-sided: the negative-frequency half folds onto k, except at DC and Nyquist which
    // have no mirror image.
    const bool unpaired = (k == 0) || (m % 2 == 0 && k == m / 2);
    out.frequency_hz[k] = static_cast<double>(k) * out.resolution_hz;
    out.psd[k] = (unpaired ? 1.0 : 2.0) * std::norm(spectrum[k]) * scale;
  }
  return out;
}

DominantFrequency dominant_frequency(std::span<const double> x, double fs_hz,
                                     const DominantFrequencySettings& s) {
  const PowerSpectrum ps = power_spectrum(x, fs_hz, s.spectrum);
  DominantFrequency out;
  const std::size_t bins = ps.psd.size();
  std::size_t best = 0;
  double best_psd = 0.0;
  for (std::size_t k = 1; k < bins; ++k) {
    const double f = ps.frequency_hz[k];
    if (f < s.min_hz || f > s.max_hz) continue;
    if (ps.psd[k] > best_psd) {
      best_psd = ps.psd[k];
      best = k;
    }
  }
  if (best == 0) return out;  // empty range or an all-zero record
  out.found = true;
  out.bin_frequency_hz = ps.frequency_hz[best];
  out.frequency_hz = out.bin_frequency_hz;

  if (s.refinement != PeakRefinement::kNone && best + 1 < bins) {
    // Quadratic on log power: for a Gaussian-like main lobe the log is a parabola, so the
    // vertex is nearly unbiased (Hann: < 0.02 bin). A floor keeps log() finite for exact zeros.
    const double floor = best_psd * 1e-300;
    const double la = std::log(std::max(ps.psd[best - 1], floor));
    const double lb = std::log(std::max(ps.psd[best], floor));
    const double lc = std::log(std::max(ps.psd[best + 1], floor));
    const double denom = la - 2.0 * lb + lc;
    const double delta = denom < 0.0 ? std::clamp(0.5 * (la - lc) / denom, -0.5, 0.5) : 0.0;
    out.frequency_hz = (static_cast<double>(best) + delta) * ps.resolution_hz;
  }

  const std::vector<double> xw = prepared(x, s.spectrum);
  const std::vector<double> w = make_window(s.spectrum.window, x.size());
  double sum_w = 0.0;
  for (double v : w) sum_w += v;
  const auto magnitude = [&](double f) { return dtft_magnitude(xw, f, fs_hz); };

  if (s.refinement == PeakRefinement::kDtftMaximum) {
    // The DTFT of the windowed record is the continuous spectrum that the bins sample; its
    // maximum near the interpolated vertex is the least-squares tone frequency (up to window
    // weighting). Half a natural bin (fs/N) either side is inside the main lobe of every
    // window offered, so the magnitude is unimodal there.
    const double half_width = 0.5 * fs_hz / static_cast<double>(x.size());
    const double lo = std::max(out.frequency_hz - half_width, 0.0);
    const double hi = std::min(out.frequency_hz + half_width, 0.5 * fs_hz);
    out.frequency_hz = golden_section_maximum(magnitude, lo, hi, 1e-10 * fs_hz);
  }
  out.amplitude = 2.0 * magnitude(out.frequency_hz) / sum_w;
  return out;
}

}  // namespace hikz
